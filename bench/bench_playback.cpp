// Playback speed of the 3-D view: a SkeletonView at 1600x1000 on a long real clip, stepping
// frames as fast as it can for ~5 s with ghosts on. Not a timed test; prints the figures.
// After the run it stops stepping and waits for the antialiased frame the view draws at rest.
//   xvfb-run -a -s "-screen 0 1600x1000x24" build/bench/keypose_bench_playback [clip]
//     [--no-ghosts] [--samples N] [--shots DIR (saves playing.png and still.png)]
// KEYPOSE_PROGRESSIVE_AA=0 and KEYPOSE_VIEW_CACHE=0 measure the view without its speed-ups.
#include "core/formats/clip_loader.h"
#include "ui/render/gl_format.h"
#include "ui/views/skeleton_view.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QSurfaceFormat>
#include <QTimer>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {
const auto kProcessStart = std::chrono::steady_clock::now();

double sinceStartMs()
{
    return std::chrono::duration<double, std::milli>(
        std::chrono::steady_clock::now() - kProcessStart)
        .count();
}
} // namespace

int main(int argc, char** argv)
{
    // Options: [clip] [--no-ghosts] [--samples N] (MSAA samples, default 4 as in the app:
    // the still frame's, or every frame's with KEYPOSE_PROGRESSIVE_AA=0).
    std::string path;
    bool ghostsOn = true;
    int samples = 4;
    std::string shots;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--no-ghosts")
            ghostsOn = false;
        else if (a == "--samples" && i + 1 < argc)
            samples = std::atoi(argv[++i]);
        else if (a == "--shots" && i + 1 < argc)
            shots = argv[++i];
        else
            path = a;
    }
    // The view's MSAA (still frame, or every frame with KEYPOSE_PROGRESSIVE_AA=0) as in the app.
    qputenv("KEYPOSE_MSAA", QByteArray::number(samples));
    keypose::ui::setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    if (path.empty()) {
        const char* dir = std::getenv("KEYPOSE_MOCAP_DIR");
        path = std::string(dir && *dir ? dir : KEYPOSE_DEFAULT_MOCAP_DIR) + "/bvh/13_10.bvh";
    }
    keypose::Clip clip;
    try {
        clip = keypose::loadClip(path);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    const int frames = clip.motion.frameCount();
    // Ghosts at one frame in 100 (a busy clip's worth of keyposes).
    std::vector<int> ghosts;
    for (int f = 50; f < frames; f += 100)
        ghosts.push_back(f);

    keypose::ui::SkeletonView view;
    view.resize(1600, 1000);
    view.setClip(&clip);
    view.setKeyposeFrames(ghosts);
    view.setGhostsVisible(ghostsOn);

    double firstDrawMs = -1;
    std::vector<double> frameMs;
    QElapsedTimer run, step;
    int frame = 0;
    bool resting = false;
    double stillMs = -1;
    QObject::connect(&view, &keypose::ui::SkeletonView::frameDrawn, [&] {
        if (resting) {
            // The first paint after the last step: the still (antialiased) frame. Its cost is
            // what is left of the interval after the view's 150 ms rest delay.
            stillMs = step.nsecsElapsed() / 1e6;
            if (!shots.empty())
                view.grabFramebuffer().save(QString::fromStdString(shots + "/still.png"));
            QTimer::singleShot(0, &app, &QApplication::quit);
            return;
        }
        if (frameMs.size() == 100 && !shots.empty())
            view.grabFramebuffer().save(QString::fromStdString(shots + "/playing.png"));
        if (firstDrawMs < 0) {
            firstDrawMs = sinceStartMs();
            run.start();
            step.start();
        } else {
            frameMs.push_back(step.nsecsElapsed() / 1e6);
            step.restart();
        }
        if (run.elapsed() > 5000) {
            resting = true;
            step.restart();
            // Without progressive antialiasing no further frame comes.
            QTimer::singleShot(3000, &app, &QApplication::quit);
            return;
        }
        frame = (frame + 1) % frames;
        view.setFrame(frame); // schedules the next paint
    });
    view.show();
    app.exec();
    if (frameMs.empty()) {
        std::fprintf(stderr, "no frame drawn\n");
        return 1;
    }
    std::vector<double> sorted = frameMs;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double p95 = sorted[std::min(sorted.size() - 1, sorted.size() * 95 / 100)];
    std::printf("clip %s: %d frames, %d joints, %zu ghosts %s, view %dx%d (dpr %.1f), MSAA %d\n",
        clip.name().c_str(), frames, clip.skeleton.jointCount(), ghosts.size(),
        ghostsOn ? "on" : "off", view.width(), view.height(), view.devicePixelRatioF(), samples);
    if (stillMs >= 0)
        std::printf("still frame drawn %.0f ms after the last step\n", stillMs);
    std::printf("time to first frameDrawn: %.0f ms from process start\n", firstDrawMs);
    std::printf("frames drawn: %zu in %.1f s\n", frameMs.size() + 1, run.elapsed() / 1000.0);
    std::printf(
        "median frame time %.2f ms (%.1f frames/s), p95 %.2f ms\n", median, 1000.0 / median, p95);
    return 0;
}
