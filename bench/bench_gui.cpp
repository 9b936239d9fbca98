// The window's speed: (1) launch to the first drawn frame of a 2,000-frame clip (process start to
// the 3-D view's first paint of the clip: Qt start-up, window, load, analysis, plots, paint);
// (2) one keypose toggle in the ranking until the plots and the 3-D view have repainted, median
// over 50 toggles; (3) playback frames painted per second; (4) with a long clip, from the end of
// the analysis (the worker pool goes idle) to a usable window: the clip's first frame drawn, the
// strip's thumbnails in view arrived, and the event loop answering (longest stall printed);
// (5) peak memory (max RSS); (6) the time window (issue 17): one zoom step and one pan step of
// the time panes until the speed plot, the scale-space plot and the timeline have repainted,
// medians, at the whole clip and at a 30 s window. Not a timed test; prints the figures. Targets:
// (1) ≤ 1 s, (2) ≤ 30 ms, (3) ≥ 60 frames/s, (4) ≤ 2 s, (5) ≤ 2× keypose-cli's peak on the same
// clip, (6) ≤ 33 ms (30 steps/s while wheeling or dragging).
//   xvfb-run -a -s "-screen 0 1600x1000x24" build/bench/keypose_bench_gui [clip] [--in-place]
// --in-place: use the clip where it is (a generated temporary file), not a copy.
#include "ui/main_window.h"
#include "ui/models/keypose_document.h"
#include "ui/models/ranking_model.h"
#include "ui/render/gl_format.h"
#include "ui/session/clip_view.h"
#include "ui/views/time_plot.h"
#include "ui/views/timeline.h"
#include "ui/views/scale_space_plot.h"
#include "ui/views/skeleton_view.h"
#include "ui/views/speed_plot.h"
#include "ui/views/keypose_strip.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QStandardPaths>
#include <QEvent>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <QTimer>
#include <QThreadPool>
#include <QWindow>
#include <algorithm>
#include <atomic>
#include <functional>
#include <sys/resource.h>
#include <thread>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {
const auto kProcessStart = std::chrono::steady_clock::now();

double sinceStartMs()
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                     kProcessStart)
        .count();
}

double peakRssMb()
{
    rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0; // KB on Linux
}

double percentile(std::vector<double> v, double p)
{
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(p * (v.size() - 1) + 0.5))];
}
}  // namespace

// Sets a flag when its watched widget receives a paint event (painted right after).
class PaintWatch : public QObject {
public:
    explicit PaintWatch(bool* flag) : m_flag(flag) {}
    bool eventFilter(QObject*, QEvent* event) override
    {
        if (event->type() == QEvent::Paint)
            *m_flag = true;
        return false;
    }

private:
    bool* m_flag;
};

int main(int argc, char** argv)
{
    keypose::ui::setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("KeyposeBench"));
    QApplication::setApplicationName(QStringLiteral("keypose"));
    QString path;
    bool inPlace = false;
    for (int i = 1; i < argc; ++i) {
        if (QByteArray(argv[i]) == "--in-place")
            inPlace = true;
        else
            path = QString::fromLocal8Bit(argv[i]);
    }
    if (path.isEmpty()) {
        const char* dir = std::getenv("KEYPOSE_MOCAP_DIR");
        path = QString::fromLocal8Bit(dir && *dir ? dir : KEYPOSE_DEFAULT_MOCAP_DIR) +
               QStringLiteral("/bvh/13_10.bvh");
    }
    // Toggles save the edits beside the clip: work on a copy, never in the shared data folder.
    QTemporaryDir scratch;
    const QString copy = scratch.filePath(QFileInfo(path).fileName());
    if (!inPlace) {
        if (!scratch.isValid() || !QFile::copy(path, copy)) {
            std::fprintf(stderr, "cannot copy %s to a temporary folder\n", qPrintable(path));
            return 1;
        }
        path = copy;
    }

    // The end of the analysis: the worker pool (QtConcurrent) going idle after it was busy,
    // watched from a thread of its own (the GUI thread may be busy right then).
    std::atomic<bool> watching { true };
    std::atomic<double> analysisEndMs { -1.0 };
    std::thread poolWatch([&] {
        bool busy = false;
        while (watching) {
            const int active = QThreadPool::globalInstance()->activeThreadCount();
            if (active > 0)
                busy = true;
            else if (busy && analysisEndMs < 0)
                analysisEndMs = sinceStartMs();
            std::this_thread::sleep_for(std::chrono::microseconds(500));
        }
    });

    const double appMs = sinceStartMs();
    keypose::ui::MainWindow window;
    const double windowMs = sinceStartMs();
    double readyMs = -1;
    QObject::connect(&window, &keypose::ui::MainWindow::clipReady, &app,
                     [&] { readyMs = sinceStartMs(); });
    window.setInteractive(false);
    window.resize(1500, 950);
    // A local loop: QApplication::quit() would close the window (Qt 6).
    QEventLoop loop;
    double firstFrameMs = -1;
    QString failure;
    QObject::connect(&window, &keypose::ui::MainWindow::firstFrameDrawn, &app, [&] {
        if (firstFrameMs < 0)
            firstFrameMs = sinceStartMs();
        loop.quit();
    });
    QObject::connect(&window, &keypose::ui::MainWindow::loadFailed, &app, [&](const QString& m) {
        failure = m;
        loop.quit();
    });
    window.openClip(path);  // as the app does: load while the window is being shown
    window.show();
    QTimer::singleShot(600000, &loop, &QEventLoop::quit);
    loop.exec();
    if (firstFrameMs < 0) {
        watching = false;
        poolWatch.join();
        std::fprintf(stderr, "bench_gui: %s\n",
                     qPrintable(failure.isEmpty() ? QStringLiteral("no frame drawn") : failure));
        return 1;
    }
    const keypose::Analysis* a = window.clipDocument()->document()->analysis();
    // Usable: the strip's thumbnails in view have arrived and the event loop answers a 10 ms
    // timer without a stall for 1 s; the longest stall over the 3 s after the first frame.
    auto* strip = window.findChild<keypose::ui::KeyposeStrip*>();
    QElapsedTimer since;
    since.start();
    double stripMs = -1, longestStall = 0, lastTick = 0, quietSince = 0, usableMs = -1;
    while (since.elapsed() < 3000 || (usableMs < 0 && since.elapsed() < 30000)) {
        QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
        const double now = since.nsecsElapsed() / 1e6;
        if (now - lastTick > 50)
            quietSince = now;  // a stall: the window was not answering
        longestStall = std::max(longestStall, now - lastTick);
        lastTick = now;
        if (stripMs < 0 && strip) {
            bool all = true;
            for (int f : strip->visibleFrames())
                all = all && !strip->thumbnail(f).isNull();
            if (all || !strip->thumbnailsAvailable())
                stripMs = sinceStartMs();
        }
        if (usableMs < 0 && stripMs >= 0 && now - quietSince >= 1000)
            usableMs = sinceStartMs() - 1000;
    }
    watching = false;
    poolWatch.join();
    std::printf("  phases: QApplication %.0f ms, window built %.0f ms, analysis ended %.0f ms, "
                "clip shown (clipReady) %.0f ms, first paint %.0f ms, strip in view %.0f ms\n",
                appMs, windowMs, analysisEndMs.load(), readyMs, firstFrameMs, stripMs);
    const double end = analysisEndMs >= 0 ? analysisEndMs.load() : readyMs;
    std::printf("analysis end to usable window: %.0f ms (first frame +%.0f ms, strip in view "
                "+%.0f ms; longest event-loop stall after the first frame %.0f ms)  "
                "[target <= 2000 ms]\n",
                usableMs - end, firstFrameMs - end, stripMs - end, longestStall);
    std::printf("launch to first drawn frame: %.0f ms (%s, %d frames; analysis %.0f ms)  "
                "[target <= 1000 ms]\n",
                firstFrameMs, a->clip.c_str(), a->frames, a->timings.total);

    // Toggles: the keypose checkbox of the top-ranked row, through the model as a click does.
    // Each measurement ends when both plots have replotted and the 3-D view has painted.
    auto* model = window.clipView()->rankingModel();
    auto* view = qobject_cast<keypose::ui::SkeletonView*>(window.clipView()->skeletonWidget());
    bool speedDone = false, scaleDone = false, viewDone = false;
    // A plot repaints either by a full replot or by replotting one buffered layer (markers,
    // highlights): both end in a paint event of the plot widget.
    PaintWatch speedWatch(&speedDone), scaleWatch(&scaleDone);
    window.clipView()->speedPlot()->installEventFilter(&speedWatch);
    window.clipView()->scaleSpacePlot()->installEventFilter(&scaleWatch);
    QObject::connect(view, &keypose::ui::SkeletonView::frameDrawn, [&] { viewDone = true; });
    std::vector<double> toggleMs, syncMs, speedMs, scaleMs, viewMs;
    QElapsedTimer clock;
    for (int i = 0; i < 52; ++i) {
        const QModelIndex cell = model->index(0, keypose::ui::RankingModel::KeyposeColumn);
        const bool on = cell.data(Qt::CheckStateRole).toInt() == Qt::Checked;
        speedDone = scaleDone = viewDone = false;
        clock.start();
        model->setData(cell, on ? Qt::Unchecked : Qt::Checked, Qt::CheckStateRole);
        const double sync = clock.nsecsElapsed() / 1e6;
        double speedAt = -1, scaleAt = -1, viewAt = -1;
        while (!(speedDone && scaleDone && viewDone) && clock.elapsed() < 2000) {
            QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
            const double now = clock.nsecsElapsed() / 1e6;
            if (speedDone && speedAt < 0)
                speedAt = now;
            if (scaleDone && scaleAt < 0)
                scaleAt = now;
            if (viewDone && viewAt < 0)
                viewAt = now;
        }
        const double ms = clock.nsecsElapsed() / 1e6;
        if (!(speedDone && scaleDone && viewDone))
            std::fprintf(stderr, "toggle %d: incomplete (speed %d scale %d view %d)\n", i,
                         speedDone, scaleDone, viewDone);
        if (i >= 2) {  // the first two warm caches (thumbnail of a new keypose)
            toggleMs.push_back(ms);
            syncMs.push_back(sync);
            speedMs.push_back(speedAt);
            scaleMs.push_back(scaleAt);
            viewMs.push_back(viewAt);
        }
    }
    std::printf("toggle a keypose -> plots + 3-D view repainted: median %.1f ms, p90 %.1f ms, "
                "max %.1f ms over %zu toggles  [target <= 30 ms]\n",
                percentile(toggleMs, 0.5), percentile(toggleMs, 0.9), percentile(toggleMs, 1.0),
                toggleMs.size());
    std::printf("  medians: edit handled (document, models, sidecar) %.1f ms; speed plot painted "
                "by %.1f ms, scale-space plot by %.1f ms, 3-D view by %.1f ms\n",
                percentile(syncMs, 0.5), percentile(speedMs, 0.5), percentile(scaleMs, 0.5),
                percentile(viewMs, 0.5));

    // Playback in the whole window at the screen's 1600×1000: frames the 3-D view paints per
    // second while playing at 1× (the cursor, timeline and strip move too).
    window.resize(1600, 1000);
    for (int i = 0; i < 20; ++i)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    int painted = 0;
    QObject::connect(view, &keypose::ui::SkeletonView::frameDrawn, [&] { ++painted; });
    const int startFrame = window.clipDocument()->playback()->frame();
    window.clipDocument()->playback()->setPlaying(true);
    QElapsedTimer playClock;
    playClock.start();
    painted = 0;
    while (playClock.elapsed() < 4000)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    const double seconds = playClock.nsecsElapsed() / 1e9;
    window.clipDocument()->playback()->setPlaying(false);
    std::printf("playback in the 1600x1000 window: %.1f frames/s painted, clip advanced %d frames "
                "in %.1f s (%.0f fps clip)  [target >= 60 frames/s]\n",
        painted / seconds, window.clipDocument()->playback()->frame() - startFrame, seconds,
        a->fps);

    // (6) The time window: zoom and pan steps, each until the three time panes have painted.
    auto* axis = window.clipView()->timeAxis();
    bool timelineDone = false;
    PaintWatch timelineWatch(&timelineDone);
    window.clipView()->timeline()->installEventFilter(&timelineWatch);
    // Each pane's paint time is taken too: the slowest pane is the step's figure.
    std::vector<double> speedPaint, scalePaint, timelinePaint;
    const auto step = [&](const std::function<void()>& change) {
        speedDone = scaleDone = timelineDone = false;
        double speedAt = -1, scaleAt = -1, timelineAt = -1;
        clock.start();
        change();
        while (!(speedDone && scaleDone && timelineDone) && clock.elapsed() < 5000) {
            QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
            const double now = clock.nsecsElapsed() / 1e6;
            if (speedDone && speedAt < 0)
                speedAt = now;
            if (scaleDone && scaleAt < 0)
                scaleAt = now;
            if (timelineDone && timelineAt < 0)
                timelineAt = now;
        }
        speedPaint.push_back(speedAt);
        scalePaint.push_back(scaleAt);
        timelinePaint.push_back(timelineAt);
        return clock.nsecsElapsed() / 1e6;
    };
    const auto settle = [] {
        for (int i = 0; i < 10; ++i)
            QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    };
    const double duration = std::max(1, a->frames - 1) / a->fps, middle = duration / 2;
    const auto measure = [&](const char* where, bool whole) {
        std::vector<double> zoomMs, panMs;
        speedPaint.clear(), scalePaint.clear(), timelinePaint.clear();
        if (whole)
            axis->fitAll();
        else
            axis->setRange(QCPRange(middle - 15.0, middle + 15.0));
        settle();
        for (int i = 0; i < 22; ++i) { // in, out, in, out … about the middle: the same two spans
            const double ms = step([&] { axis->zoomAbout(middle, i % 2 ? 1 / 1.25 : 1.25); });
            if (i >= 2)
                zoomMs.push_back(ms);
        }
        if (whole)
            axis->zoomAbout(middle, 1.25); // at fit all a pan has nowhere to go
        settle();
        for (int i = 0; i < 22; ++i) { // 10 % of the span a step, forth and back (never clamped)
            const double shift = (i % 2 ? -0.1 : 0.1) * axis->range().size();
            const double ms = step([&] { axis->panBy(shift); });
            if (i >= 2)
                panMs.push_back(ms);
        }
        std::printf("time window at %s (%.0f s shown): zoom step -> 3 time panes repainted median "
                    "%.1f ms (max %.1f), pan step median %.1f ms (max %.1f)  [target <= 33 ms]\n",
                    where, axis->range().size(), percentile(zoomMs, 0.5), percentile(zoomMs, 1.0),
                    percentile(panMs, 0.5), percentile(panMs, 1.0));
        std::printf("  medians over both: speed plot painted by %.1f ms, scale-space plot by %.1f "
                    "ms, timeline by %.1f ms\n",
                    percentile(speedPaint, 0.5), percentile(scalePaint, 0.5),
                    percentile(timelinePaint, 0.5));
    };
    window.resize(1600, 1000);
    settle();
    measure("the whole clip", true);
    measure("a 30 s window", false);
    axis->fitAll();

    std::printf("peak memory (max RSS) of the window: %.0f MB  [target <= 2x keypose-cli's "
                "peak on the same clip]\n",
                peakRssMb());
    return 0;
}
