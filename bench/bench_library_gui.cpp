// The library window's speed and memory (issue 7), under Xvfb; prints the figures:
//   (1) re-open: openLibrary() to the grid's first paint with its tiles (target ≤ 300 ms);
//   (2) scrolling the whole grid a page per 16 ms while thumbnails arrive: the longest stall
//       of the UI thread's event loop (target ≤ 50 ms), measured by a zero-timer heartbeat;
//   (3) thumbnails per second at 160 px through the scheduler's workers (load clip, render,
//       PNG-encode; no database), software GL (target ≥ 200/s);
//   (4) the process's peak memory (VmHWM) with the library open and scrolled (target ≤ 500 MB);
//   (5) opening a ~2,000-frame clip whose analysis is cached, to its first drawn frame (target
//       ≤ 100 ms), beside the same open with the cache bypassed (issue 15).
//   xvfb-run -a -s "-screen 0 1600x1000x24" build/bench/keypose_bench_library_gui [LIBRARY_DIR]
// LIBRARY_DIR should be indexed already (keypose-cli index DIR); without it a temporary copy of
// the shared clips is indexed first (opened twice: the figure is for the second opening).
#include "ui/library/hover_player.h"
#include "ui/library/library_grid.h"
#include "ui/library/library_model.h"
#include "ui/library/library_window.h"
#include "ui/library/thumbnail_scheduler.h"
#include "ui/render/gl_format.h"
#include "ui/session/clip_session.h"
#include "ui/session/clip_view.h"

#include <QApplication>
#include <QDirIterator>
#include <QElapsedTimer>
#include <QFile>
#include <QScrollBar>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <string>

using namespace keypose;
using namespace keypose::ui;

namespace {

long peakRssKb()
{
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0)
            return std::stol(line.substr(6));
    return -1;
}

// Sets `painted` on the first paint of the watched widget once `ready` holds.
class FirstPaint : public QObject {
public:
    std::function<bool()> ready;
    qint64 at = -1;
    QElapsedTimer* clock = nullptr;
    bool eventFilter(QObject* o, QEvent* e) override
    {
        if (e->type() == QEvent::Paint && at < 0 && ready && ready())
            at = clock->nsecsElapsed();
        return QObject::eventFilter(o, e);
    }
};

QString copyShared(const QTemporaryDir& dir)
{
    const QByteArray env = qgetenv("KEYPOSE_MOCAP_DIR");
    const QString from = env.isEmpty() ? QStringLiteral(KEYPOSE_DEFAULT_MOCAP_DIR)
                                       : QString::fromLocal8Bit(env);
    const QString to = dir.filePath(QStringLiteral("mocap"));
    QDirIterator it(from, QDir::Files, QDirIterator::Subdirectories);
    while (it.hasNext()) {
        const QString source = it.next();
        const QString target = QDir(to).filePath(QDir(from).relativeFilePath(source));
        QDir().mkpath(QFileInfo(target).absolutePath());
        QFile::copy(source, target);
    }
    return to;
}

}  // namespace

int main(int argc, char** argv)
{
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    QStandardPaths::setTestModeEnabled(true);
    // KEYPOSE_BENCH_TILE_SIZE=200: (1) and (2) at that thumbnail size (issue 17: the largest).
    const int tileSize = qEnvironmentVariableIsSet("KEYPOSE_BENCH_TILE_SIZE")
        ? qEnvironmentVariableIntValue("KEYPOSE_BENCH_TILE_SIZE")
        : TileLayout::kDefaultThumb;
    QSettings().setValue(QStringLiteral("library/tileSize"), tileSize);
    QTemporaryDir temp;
    QString root = argc > 1 ? QFileInfo(QString::fromLocal8Bit(argv[1])).absoluteFilePath()
                            : QString();
    if (root.isEmpty()) {
        root = copyShared(temp);
        LibraryWindow first;
        first.setInteractive(false);
        QSignalSpy indexed(&first, &LibraryWindow::indexingFinished);
        first.openLibrary(root);
        if (!QTest::qWaitFor([&] { return !indexed.isEmpty(); }, 600000)) {
            std::fprintf(stderr, "indexing did not finish\n");
            return 1;
        }
    }

    // (1) Re-open to the first painted screen of tiles.
    QElapsedTimer clock;
    auto window = std::make_unique<LibraryWindow>();
    LibraryWindow& w = *window;
    w.setInteractive(false);
    w.resize(1600, 1000);
    FirstPaint watch;
    watch.clock = &clock;
    watch.ready = [&] { return w.filterModel()->rowCount() > 0; };
    w.grid()->viewport()->installEventFilter(&watch);
    qint64 openedAt = -1;
    QObject::connect(&w, &LibraryWindow::libraryOpened, [&] { openedAt = clock.nsecsElapsed(); });
    clock.start();
    w.openLibrary(root);
    w.show();
    if (!QTest::qWaitFor([&] { return watch.at >= 0; }, 60000))
        std::fprintf(stderr, "bench: timed out waiting for the first screen; the figure below is wrong\n");
    const double firstScreenMs = watch.at / 1e6;
    const int clips = w.model()->rowCount();
    std::printf("library: %s, %d clips, tiles of %d px thumbnails\n", qPrintable(root), clips,
                w.grid()->thumbSize());
    std::printf("(1) re-open to the first screen of tiles: %.0f ms (target <= 300; databases "
                "open and rows read after %.0f ms)\n",
                firstScreenMs, openedAt / 1e6);

    // (2) The whole grid, a page per 16 ms, while thumbnails arrive: the longest stall.
    QTest::qWait(200);
    QScrollBar* bar = w.grid()->verticalScrollBar();
    qint64 last = clock.nsecsElapsed(), worst = 0;
    std::vector<qint64> gaps;
    QTimer heartbeat;
    heartbeat.setInterval(0);
    QObject::connect(&heartbeat, &QTimer::timeout, [&] {
        const qint64 now = clock.nsecsElapsed();
        worst = std::max(worst, now - last);
        gaps.push_back(now - last);
        last = now;
    });
    bool done = false;
    QTimer scroller;
    scroller.setInterval(16);
    QObject::connect(&scroller, &QTimer::timeout, [&] {
        if (bar->value() >= bar->maximum()) {
            done = true;
            return;
        }
        bar->setValue(bar->value() + bar->pageStep());
    });
    const qint64 scrollStart = clock.nsecsElapsed();
    const int renderedBefore = w.thumbnails()->renderedCount();
    const int cachedBefore = w.thumbnails()->cachedCount();
    last = clock.nsecsElapsed();
    heartbeat.start();
    scroller.start();
    if (!QTest::qWaitFor([&] { return done; }, 600000))
        std::fprintf(stderr, "bench: timed out waiting for the index; the figure below is wrong\n");
    heartbeat.stop();
    scroller.stop();
    const double scrollSeconds = (clock.nsecsElapsed() - scrollStart) / 1e9;
    std::sort(gaps.begin(), gaps.end());
    const auto over50 = std::count_if(gaps.begin(), gaps.end(), [](qint64 g) { return g > 50e6; });
    std::printf("(2) scrolled %d px in %.1f s: longest UI stall %.1f ms (target <= 50), 99th "
                "percentile %.1f ms, %d stalls over 50 ms; meanwhile %d thumbnails rendered, %d "
                "read from cache.db\n",
                bar->maximum(), scrollSeconds, worst / 1e6,
                gaps.empty() ? 0.0 : gaps[size_t(0.99 * double(gaps.size() - 1))] / 1e6,
                int(over50),
                w.thumbnails()->renderedCount() - renderedBefore,
                w.thumbnails()->cachedCount() - cachedBefore);
    std::printf("(4) peak memory with the library open and scrolled: %.0f MB (target <= 500)\n",
                peakRssKb() / 1024.0);

    // (6) Hover playback (issue 17): a tile in view plays its clip for 3 s; the frames the
    // player hands to the tile per second (rendered off the UI thread) and the longest UI stall
    // meanwhile.
    {
        w.setHoverPlays(true);
        bar->setValue(0);
        QTest::qWait(300);
        HoverPlayer* player = w.hoverPlayer();
        const std::vector<int> rows = w.grid()->visibleRows();
        if (!rows.empty()) {
            w.grid()->hoverAt(rows.front(), 0.5);
            QTest::qWaitFor([&] { return player->delivered() > 0; }, 10000);
            const int before = player->delivered();
            qint64 worstHover = 0, lastBeat = clock.nsecsElapsed();
            QTimer beat;
            beat.setInterval(0);
            QObject::connect(&beat, &QTimer::timeout, [&] {
                const qint64 now = clock.nsecsElapsed();
                worstHover = std::max(worstHover, now - lastBeat);
                lastBeat = now;
            });
            const qint64 start = clock.nsecsElapsed();
            beat.start();
            QTest::qWait(3000);
            beat.stop();
            const double seconds = (clock.nsecsElapsed() - start) / 1e9;
            std::printf("(6) hover playback at %d px: %.1f frames/s delivered to the tile "
                        "(target ~24), longest UI stall meanwhile %.1f ms\n",
                        w.grid()->thumbSize(), (player->delivered() - before) / seconds,
                        worstHover / 1e6);
            w.grid()->hoverAt(-1, 0);
        }
        w.setHoverPlays(false);
    }

    // (5) Opening a library clip of about 2,000 frames whose analysis is cached: openClip() to
    // the 3-D view's first drawn frame, reading the cached analysis (issue 15) and with the
    // cache bypassed (the clip analysed again, as before), alternated, median of 5 each.
    {
        const library::ClipRow* pick = nullptr;
        for (const library::ClipRow& c : w.model()->clips())
            if (c.problem.empty() && !c.missing && c.analysed
                && (!pick || std::abs(c.frames - 2000) < std::abs(pick->frames - 2000)))
                pick = &c;
        if (pick) {
            const qint64 id = pick->id;
            const int frames = pick->frames;
            const std::string rel = pick->relPath;
            std::vector<double> cached, analysed, cachedWorker, analysedWorker;
            for (int rep = 0; rep < 10; ++rep) {
                const bool useCache = rep % 2 == 0;
                w.setReadsCachedAnalysis(useCache);
                QSignalSpy drawn(w.clipView(), &ClipView::firstFrameDrawn);
                QSignalSpy worker(w.clipDocument()->session(), &ClipSession::opened);
                QElapsedTimer open;
                open.start();
                w.openClip(id);
                if (!QTest::qWaitFor([&] { return !drawn.isEmpty(); }, 120000))
                    break;
                (useCache ? cached : analysed).push_back(open.nsecsElapsed() / 1e6);
                if (!worker.isEmpty()) // the worker's part: read the file (+ analyse)
                    (useCache ? cachedWorker : analysedWorker)
                        .push_back(worker.front().at(0).toDouble());
            }
            w.setReadsCachedAnalysis(true);
            w.showLibrary();
            auto median = [](std::vector<double> v) {
                std::sort(v.begin(), v.end());
                return v.empty() ? -1.0 : v[v.size() / 2];
            };
            std::printf("(5) open a %d-frame library clip (%s) to its first drawn frame: %.0f ms "
                        "with the cached analysis (target <= 100), %.0f ms analysed again (the "
                        "figure before issue 15); medians of %zu and %zu\n",
                        frames, rel.c_str(), median(cached), median(analysed), cached.size(),
                        analysed.size());
            std::printf("    of which on the worker thread (read the file, analyse or not): %.0f ms "
                        "cached, %.0f ms analysed again\n",
                        median(cachedWorker), median(analysedWorker));
        }
    }

    // (3) Thumbnails per second through the workers alone (no database), 160 px.
    std::vector<library::ClipRow> rows = w.model()->clips();
    std::vector<ThumbnailKey> keys;
    std::map<std::int64_t, QString> paths;
    for (const library::ClipRow& c : rows) {
        if (!c.problem.empty() || c.missing)
            continue;
        paths[c.id] = QDir(root).filePath(QString::fromStdString(c.relPath));
        for (int f : c.keyposes)
            keys.push_back({c.id, f});
        if (keys.size() >= 600)
            break;
    }
    window.reset();
    ThumbnailScheduler::Source source;
    source.clipPath = [paths](std::int64_t id) {
        const auto it = paths.find(id);
        return it == paths.end() ? QString() : it->second;
    };
    source.store = [](std::int64_t, int, int, const QByteArray&) {};
    ThumbnailScheduler scheduler(source, 160, QSize(TileLayout::kDefaultThumb, TileLayout::kDefaultThumb), 1.0);
    // Warm-up (GL context, shaders) on one thumbnail, then the timed batch.
    QSignalSpy idle(&scheduler, &ThumbnailScheduler::idle);
    scheduler.request({keys.front()});
    if (!QTest::qWaitFor([&] { return !idle.isEmpty(); }, 60000))
        std::fprintf(stderr, "bench: timed out waiting for the thumbnails; the figure below is wrong\n");
    idle.clear();
    QElapsedTimer t;
    t.start();
    std::vector<ThumbnailKey> batch(keys.begin() + 1, keys.end());
    scheduler.request(batch);
    if (!QTest::qWaitFor([&] { return !idle.isEmpty(); }, 600000))
        std::fprintf(stderr, "bench: timed out waiting for the thumbnails; the figure below is wrong\n");
    const double seconds = t.nsecsElapsed() / 1e9;
    std::printf("(3) thumbnails at 160 px (read clip + render + PNG, %d workers): %d in %.2f s = "
                "%.0f/s (target >= 200)\n",
                scheduler.workerCount(), scheduler.renderedCount() - 1, seconds,
                (scheduler.renderedCount() - 1) / seconds);
    return 0;
}
