// Thumbnails per second at 160 px through the library's ThumbnailScheduler (two workers, each
// its own offscreen GL context; read clip + render + PNG-encode, no database): the figure (3) of
// keypose_bench_library_gui, without the window, so that it runs both under X and with no display
// at all (EGL surfaceless, ui/render/headless_gl). bench/run prints the two side by side.
//   keypose_bench_thumbnails LIBRARY_DIR          (indexed: keypose-cli index DIR)
// The route is the CLI's: no DISPLAY / WAYLAND_DISPLAY selects the headless one.
#include "core/library/library.h"
#include "ui/library/library_grid.h"
#include "ui/library/thumbnail_scheduler.h"
#include "ui/render/gl_format.h"
#include "ui/render/headless_gl.h"

#include <QDir>
#include <QElapsedTimer>
#include <QGuiApplication>
#include <QSignalSpy>
#include <QTest>
#include <cstdio>
#include <map>
#include <memory>
#include <sys/resource.h>

using namespace keypose;
using namespace keypose::ui;

namespace {

// CPU seconds of this process so far (every thread, llvmpipe's included).
double cpuSeconds()
{
    rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

} // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: keypose_bench_thumbnails LIBRARY_DIR\n");
        return 2;
    }
    const bool headless = displayMissing();
    if (headless)
        selectHeadlessPlatform();
    else
        setDefaultSurfaceFormat();
    QGuiApplication app(argc, argv);
    const QString root = QDir(QString::fromLocal8Bit(argv[1])).absolutePath();
    std::unique_ptr<library::Library> lib;
    try {
        lib = library::Library::open(root.toStdString());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keypose_bench_thumbnails: %s\n", e.what());
        return 1;
    }
    // The same keys as keypose_bench_library_gui's (3): the keyposes of the clips in list order,
    // 600 at most.
    std::vector<ThumbnailKey> keys;
    std::map<std::int64_t, QString> paths;
    for (const library::ClipRow& c : lib->clips()) {
        if (!c.problem.empty() || c.missing)
            continue;
        paths[c.id] = QDir(root).filePath(QString::fromStdString(c.relPath));
        for (int f : c.keyposes)
            keys.push_back({ c.id, f });
        if (keys.size() >= 600)
            break;
    }
    if (keys.size() < 2) {
        std::fprintf(
            stderr, "keypose_bench_thumbnails: %s has no analysed keyposes\n", qPrintable(root));
        return 1;
    }
    ThumbnailScheduler::Source source;
    source.clipPath = [paths](std::int64_t id) {
        const auto it = paths.find(id);
        return it == paths.end() ? QString() : it->second;
    };
    source.store = [](std::int64_t, int, int, const QByteArray&) {};
    ThumbnailScheduler scheduler(source, 160, QSize(TileLayout::kDefaultThumb, TileLayout::kDefaultThumb), 1.0);
    // Warm-up (GL context, shaders) on one thumbnail, then the timed batch.
    QSignalSpy idle(&scheduler, &ThumbnailScheduler::idle);
    scheduler.request({ keys.front() });
    const bool warm = QTest::qWaitFor([&] { return !idle.isEmpty(); }, 60000);
    if (!warm || !scheduler.available() || scheduler.renderedCount() != 1) {
        std::fprintf(stderr, "keypose_bench_thumbnails: no offscreen GL (%s)\n",
            qPrintable(QGuiApplication::platformName()));
        return 1;
    }
    idle.clear();
    QElapsedTimer t;
    const double cpu0 = cpuSeconds();
    t.start();
    scheduler.request(std::vector<ThumbnailKey>(keys.begin() + 1, keys.end()));
    if (!QTest::qWaitFor([&] { return !idle.isEmpty(); }, 600000)) {
        std::fprintf(stderr, "keypose_bench_thumbnails: not done after 600 s\n");
        return 1;
    }
    const double seconds = t.nsecsElapsed() / 1e9;
    const double cpu = cpuSeconds() - cpu0;
    const int n = scheduler.renderedCount() - 1;
    // As bench/run's index figures: per wall second, and per 2 dedicated cores (n / (CPU / 2)),
    // the figure to read when other work shares the machine.
    std::printf("thumbnails at 160 px, %s (read clip + render + PNG, %d workers): %d in %.2f s = "
                "%.0f/s (target >= 200); CPU %.2f s = %.0f/s per 2 dedicated cores\n",
        headless ? "no display (EGL surfaceless)" : "X (Xvfb)", scheduler.workerCount(), n, seconds,
        n / seconds, cpu, 2 * n / cpu);
    return 0;
}
