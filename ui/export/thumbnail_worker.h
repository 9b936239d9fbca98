// Renders thumbnails off the UI thread: a ThumbnailRenderer on a thread of its own, fed a queue
// of poses (one motion row each, never the clip itself, so the clip may be replaced at any time)
// and handing back images through a queued signal. The queue is replaced, not appended to: the
// latest request (what is on screen now) wins. Where the platform cannot use OpenGL on a second
// thread (QOpenGLContext::supportsThreadedOpenGL), the same queue is rendered on the GUI thread
// one image per event-loop pass, so the UI still never waits for more than one thumbnail.
#pragma once

#include "core/model/skeleton.h"
#include "ui/export/thumbnail_renderer.h"
#include "ui/render/skeleton_mesh.h"

#include <QImage>
#include <QObject>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

class QOffscreenSurface;

namespace keypose::ui {

// What every pose of one clip shares: a copy of its skeleton and its measurements.
struct ThumbnailScene {
    Skeleton skeleton;
    SceneMetrics metrics;
};

struct ThumbnailJob {
    std::shared_ptr<const ThumbnailScene> scene;
    int frame = 0;            // handed back with the image
    std::vector<float> row;   // the frame's motion channels
    ThumbnailOptions options;
    quint64 ticket = 0;       // the caller's generation, handed back with the image
};

class ThumbnailWorker : public QObject {
    Q_OBJECT
public:
    // Call on the GUI thread (it creates the offscreen surface there).
    explicit ThumbnailWorker(QObject* parent = nullptr);
    ~ThumbnailWorker() override; // waits for the image being drawn, drops the rest

    // Replaces what is still waiting with `jobs` (drawn in this order).
    void setJobs(std::vector<ThumbnailJob> jobs);
    void clear() { setJobs({}); }
    bool threaded() const { return m_threaded; }

signals:
    void rendered(quint64 ticket, int frame, const QImage& image);
    void failed(const QString& reason); // no GL: nothing more will be rendered

private:
    void run();             // the worker thread's loop
    void renderNextInline(); // the GUI-thread fallback: one job per call
    bool renderOne(ThumbnailRenderer& renderer, const ThumbnailJob& job);

    std::unique_ptr<QOffscreenSurface> m_surface;
    bool m_threaded = false;
    std::mutex m_mutex;
    std::condition_variable m_wake;
    std::deque<ThumbnailJob> m_jobs;
    int m_inFlightFrame = -1; // the job being drawn (not queued again)
    quint64 m_inFlightTicket = 0;
    bool m_stop = false;
    bool m_failed = false;
    std::thread m_thread;
    std::unique_ptr<ThumbnailRenderer> m_inlineRenderer;
    bool m_inlineScheduled = false;
};

} // namespace keypose::ui
