#include "ui/library/hover_player.h"

#include "core/formats/clip_loader.h"
#include "core/kinematics/upright.h"
#include "ui/export/thumbnail_worker.h"

#include <QFuture>
#include <QtConcurrent/QtConcurrentRun>
#include <cmath>

namespace keypose::ui {

namespace {
// Frames are asked for at up to 60 per second; the clip's own rate decides which frame (real
// speed: frame = elapsed × fps, looped), so a slow renderer skips frames, never slows motion.
constexpr int kTickMs = 16;

struct Loaded {
    std::shared_ptr<const Clip> clip;
    std::shared_ptr<const ThumbnailScene> scene;
};
} // namespace

HoverPlayer::HoverPlayer(QObject* parent)
    : QObject(parent)
{
    m_timer.setInterval(kTickMs);
    m_timer.setTimerType(Qt::PreciseTimer);
    connect(&m_timer, &QTimer::timeout, this, &HoverPlayer::tick);
}

HoverPlayer::~HoverPlayer() = default; // the worker waits for the image being drawn

void HoverPlayer::play(qint64 clip, const QString& path, QSize pixels)
{
    if (clip == m_clip && pixels == m_pixels)
        return;
    stop();
    if (m_failed || clip < 0 || path.isEmpty() || pixels.isEmpty())
        return;
    m_clip = clip;
    m_pixels = pixels;
    m_delivered = 0;
    m_dropped = 0;
    const quint64 generation = m_generation;
    QtConcurrent::run([path] {
        Loaded out;
        try {
            auto c = std::make_shared<Clip>(uprightForDrawing(loadClip(path.toStdString())));
            if (c->skeleton.jointCount() > 0 && c->motion.frameCount() > 0) {
                auto scene = std::make_shared<ThumbnailScene>();
                scene->skeleton = c->skeleton;
                scene->metrics = measureClip(*c);
                out.scene = std::move(scene);
                out.clip = std::move(c);
            }
        } catch (const std::exception&) { // a bad file: the tile keeps its strip
        }
        return out;
    }).then(this, [this, generation](const Loaded& loaded) {
        if (generation != m_generation || !loaded.clip)
            return; // stopped (or another clip) meanwhile
        m_motion = loaded.clip;
        m_scene = loaded.scene;
        if (!m_worker) {
            m_worker = std::make_unique<ThumbnailWorker>();
            connect(m_worker.get(), &ThumbnailWorker::rendered, this, &HoverPlayer::onRendered);
            connect(m_worker.get(), &ThumbnailWorker::failed, this, [this] {
                m_failed = true;
                stop();
            });
        }
        m_clock.start();
        tick();
        m_timer.start();
    });
}

void HoverPlayer::stop()
{
    ++m_generation; // whatever is drawn or loaded for the old one is dropped when it arrives
    m_timer.stop();
    if (m_worker)
        m_worker->clear();
    const bool had = !m_image.isNull();
    const qint64 was = m_clip;
    m_clip = -1;
    m_motion.reset();
    m_scene.reset();
    m_image = {};
    m_frame = -1;
    m_asked = -1;
    if (had)
        emit frameReady(was, -1); // the tile draws its strip again
}

void HoverPlayer::tick()
{
    if (!m_motion || !m_worker)
        return;
    const Motion& motion = m_motion->motion;
    const int count = motion.frameCount();
    const double seconds = m_clock.nsecsElapsed() * 1e-9;
    const int frame = int(std::fmod(std::floor(seconds / motion.frameTime), double(count)));
    if (frame == m_asked)
        return;
    m_asked = frame;
    ThumbnailJob job;
    job.scene = m_scene;
    job.frame = frame;
    job.options.size = m_pixels;
    job.ticket = m_generation;
    const float* row = motion.values.row(frame).data();
    job.row.assign(row, row + motion.values.cols());
    std::vector<ThumbnailJob> jobs;
    jobs.push_back(std::move(job));
    m_worker->setJobs(std::move(jobs)); // replaces a frame still waiting: the latest wins
}

void HoverPlayer::onRendered(quint64 ticket, int frame, const QImage& image)
{
    if (ticket != m_generation || m_clip < 0) {
        ++m_dropped;
        return;
    }
    m_image = image;
    m_frame = frame;
    ++m_delivered;
    emit frameReady(m_clip, frame);
}

} // namespace keypose::ui
