#include "ui/export/thumbnail_worker.h"

#include "ui/render/gl_format.h"

#include <QMetaObject>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QTimer>
#include <exception>

namespace keypose::ui {

ThumbnailWorker::ThumbnailWorker(QObject* parent)
    : QObject(parent)
{
    // KEYPOSE_THUMBNAIL_THREAD=0 renders on the GUI thread (one image per event-loop pass).
    m_threaded = QOpenGLContext::supportsThreadedOpenGL()
        && qEnvironmentVariable("KEYPOSE_THUMBNAIL_THREAD") != QLatin1String("0");
    if (!m_threaded)
        return;
    // Qt's rule: an offscreen surface is created on the GUI thread, used from any thread.
    m_surface = std::make_unique<QOffscreenSurface>();
    m_surface->setFormat(surfaceFormat());
    m_surface->create();
    m_thread = std::thread([this] { run(); });
}

ThumbnailWorker::~ThumbnailWorker()
{
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_stop = true;
        m_jobs.clear();
    }
    m_wake.notify_all();
    if (m_thread.joinable())
        m_thread.join();
}

void ThumbnailWorker::setJobs(std::vector<ThumbnailJob> jobs)
{
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_failed)
            return;
        m_jobs.clear();
        for (ThumbnailJob& job : jobs)
            if (job.frame != m_inFlightFrame || job.ticket != m_inFlightTicket)
                m_jobs.push_back(std::move(job));
    }
    if (m_threaded) {
        m_wake.notify_one();
    } else if (!m_inlineScheduled && !m_jobs.empty()) {
        m_inlineScheduled = true;
        QTimer::singleShot(0, this, &ThumbnailWorker::renderNextInline);
    }
}

bool ThumbnailWorker::renderOne(ThumbnailRenderer& renderer, const ThumbnailJob& job)
{
    try {
        const QImage image = renderer.render(job.scene->skeleton, job.scene->metrics,
            job.row.empty() ? nullptr : job.row.data(), job.options);
        emit rendered(job.ticket, job.frame, image); // queued to the GUI thread's receivers
        return true;
    } catch (const std::exception& e) {
        emit failed(QString::fromUtf8(e.what()));
        return false;
    }
}

void ThumbnailWorker::run()
{
    std::unique_ptr<ThumbnailRenderer> renderer;
    try {
        // The context is created here, so it belongs to this thread.
        renderer = std::make_unique<ThumbnailRenderer>(m_surface.get());
    } catch (const std::exception& e) {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_failed = true;
            m_jobs.clear();
        }
        emit failed(QString::fromUtf8(e.what()));
        return;
    }
    for (;;) {
        ThumbnailJob job;
        {
            std::unique_lock<std::mutex> lock(m_mutex);
            m_wake.wait(lock, [this] { return m_stop || !m_jobs.empty(); });
            if (m_stop)
                break;
            job = std::move(m_jobs.front());
            m_jobs.pop_front();
            m_inFlightFrame = job.frame;
            m_inFlightTicket = job.ticket;
        }
        const bool ok = renderOne(*renderer, job);
        std::lock_guard<std::mutex> lock(m_mutex);
        m_inFlightFrame = -1;
        if (!ok) {
            m_failed = true;
            m_jobs.clear();
            break;
        }
    }
    renderer.reset(); // GL objects go with the context, on this thread
}

void ThumbnailWorker::renderNextInline()
{
    m_inlineScheduled = false;
    if (m_jobs.empty() || m_failed)
        return;
    if (!m_inlineRenderer) {
        try {
            m_inlineRenderer = std::make_unique<ThumbnailRenderer>();
        } catch (const std::exception& e) {
            m_failed = true;
            m_jobs.clear();
            emit failed(QString::fromUtf8(e.what()));
            return;
        }
    }
    const ThumbnailJob job = std::move(m_jobs.front());
    m_jobs.pop_front();
    if (!renderOne(*m_inlineRenderer, job)) {
        m_failed = true;
        m_jobs.clear();
        return;
    }
    if (!m_jobs.empty()) {
        m_inlineScheduled = true;
        QTimer::singleShot(0, this, &ThumbnailWorker::renderNextInline);
    }
}

} // namespace keypose::ui
