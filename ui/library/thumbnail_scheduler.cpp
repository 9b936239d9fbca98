#include "ui/library/thumbnail_scheduler.h"

#include "core/formats/clip_loader.h"
#include "core/kinematics/upright.h"
#include "ui/export/thumbnail_renderer.h"

#include <QBuffer>
#include <QThread>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>

namespace keypose::ui {

namespace {

quint64 cacheKey(std::int64_t clip, int frame)
{
    return (quint64(clip) << 24) | quint64(frame & 0xffffff);
}

}  // namespace

struct ThumbnailScheduler::Worker {
    ThumbnailScheduler* owner;
    Source source;
    int renderSize;
    QSize pixels;  // display size in device pixels

    std::mutex mutex;
    std::condition_variable wake;
    std::deque<ThumbnailKey> queue;
    bool stop = false;
    std::atomic<int> rendered {0};
    std::atomic<int> cached {0};
    QThread* thread = nullptr;

    // Worker-thread state.
    std::unique_ptr<ThumbnailRenderer> renderer;
    std::int64_t clipId = -1;
    std::shared_ptr<Clip> clip;

    void run()
    {
        // Below the UI's priority: the window stays responsive while the cache fills.
        QThread::currentThread()->setPriority(QThread::LowPriority);
        bool gl = true;
        while (true) {
            ThumbnailKey key;
            {
                std::unique_lock lock(mutex);
                wake.wait(lock, [&] { return stop || !queue.empty(); });
                if (stop)
                    break;
                key = queue.front();
                queue.pop_front();
            }
            QImage image;
            if (source.load)
                if (std::optional<QByteArray> png = source.load(key.clip, key.frame, renderSize))
                    if (image.loadFromData(*png, "PNG"))
                        ++cached;
            if (image.isNull() && gl)
                image = render(key, gl);
            if (!image.isNull()) {
                const QImage shown = image.scaled(pixels, Qt::KeepAspectRatio,
                                                  Qt::SmoothTransformation);
                QMetaObject::invokeMethod(owner, [o = owner, key, shown] {
                    o->deliver(key.clip, key.frame, shown);
                }, Qt::QueuedConnection);
            }
            bool empty;
            {
                std::lock_guard lock(mutex);
                empty = queue.empty();
            }
            if (empty)
                QMetaObject::invokeMethod(owner, [o = owner] { emit o->idle(); },
                                          Qt::QueuedConnection);
        }
        renderer.reset();  // its GL context belongs to this thread
        clip.reset();
    }

    QImage render(ThumbnailKey key, bool& gl)
    {
        try {
            if (!renderer)
                renderer = std::make_unique<ThumbnailRenderer>();
        } catch (const std::exception& e) {
            gl = false;
            QMetaObject::invokeMethod(owner, [o = owner, m = QString::fromUtf8(e.what())] {
                o->unavailable(m);
            }, Qt::QueuedConnection);
            return {};
        }
        if (clipId != key.clip) {
            clip.reset();
            clipId = key.clip;
            try {
                const QString path = source.clipPath ? source.clipPath(key.clip) : QString();
                if (path.isEmpty())
                    throw std::runtime_error("unknown clip");
                clip = std::make_shared<Clip>(uprightForDrawing(loadClip(path.toStdString())));
            } catch (const std::exception& e) {
                QMetaObject::invokeMethod(owner, [o = owner, c = key.clip,
                                                  m = QString::fromUtf8(e.what())] {
                    o->clipFailed(c, m);
                }, Qt::QueuedConnection);
            }
        }
        if (!clip)
            return {};
        ThumbnailOptions options;
        options.size = QSize(renderSize, renderSize);
        QImage image = renderer->render(*clip, key.frame, options);
        ++rendered;
        if (source.store) {
            QByteArray png;
            QBuffer buffer(&png);
            buffer.open(QIODevice::WriteOnly);
            // Quality 80 is little compression: fast to write, still small at 160 px.
            if (image.save(&buffer, "PNG", 80))
                source.store(key.clip, key.frame, renderSize, png);
        }
        return image;
    }
};

ThumbnailScheduler::ThumbnailScheduler(Source source, int renderSize, QSize displaySize,
                                       qreal devicePixelRatio, QObject* parent)
    : QObject(parent)
    , m_renderSize(renderSize)
    , m_displaySize(displaySize)
    , m_dpr(devicePixelRatio)
    , m_worker(std::make_unique<Worker>())
{
    // 128 MB of display pixmaps (about 1,500 at 2× of 76 px); the rest is one cache read away.
    m_pixmaps.setMaxCost(128 * 1024);
    Worker& w = *m_worker;
    w.owner = this;
    w.source = std::move(source);
    w.renderSize = renderSize;
    w.pixels = (QSizeF(displaySize) * devicePixelRatio).toSize();
    w.thread = QThread::create([&w] { w.run(); });
    w.thread->setObjectName(QStringLiteral("keypose-thumbnails"));
    w.thread->start();
}

ThumbnailScheduler::~ThumbnailScheduler()
{
    {
        std::lock_guard lock(m_worker->mutex);
        m_worker->stop = true;
        m_worker->queue.clear();
    }
    m_worker->wake.notify_all();
    m_worker->thread->wait();
    delete m_worker->thread;
}

void ThumbnailScheduler::request(const std::vector<ThumbnailKey>& wanted)
{
    std::deque<ThumbnailKey> queue;
    QSet<quint64> seen;
    for (const ThumbnailKey& k : wanted) {
        const quint64 key = cacheKey(k.clip, k.frame);
        if (m_pixmaps.contains(key) || m_failedClips.contains(k.clip) || seen.contains(key))
            continue;
        seen.insert(key);
        queue.push_back(k);
    }
    {
        std::lock_guard lock(m_worker->mutex);
        m_worker->queue = std::move(queue);
    }
    m_worker->wake.notify_one();
}

const QPixmap* ThumbnailScheduler::find(ThumbnailKey key) const
{
    return m_pixmaps.object(cacheKey(key.clip, key.frame));
}

void ThumbnailScheduler::forget(std::int64_t clip)
{
    m_failedClips.remove(clip);
    const QList<quint64> keys = m_pixmaps.keys();
    for (quint64 k : keys)
        if (qint64(k >> 24) == clip)
            m_pixmaps.remove(k);
}

int ThumbnailScheduler::queued() const
{
    std::lock_guard lock(m_worker->mutex);
    return int(m_worker->queue.size());
}

int ThumbnailScheduler::renderedCount() const { return m_worker->rendered; }
int ThumbnailScheduler::cachedCount() const { return m_worker->cached; }

void ThumbnailScheduler::deliver(qint64 clip, int frame, const QImage& image)
{
    auto* pixmap = new QPixmap(QPixmap::fromImage(image));
    pixmap->setDevicePixelRatio(m_dpr);
    m_pixmaps.insert(cacheKey(clip, frame), pixmap,
                     qMax(1, int(image.sizeInBytes() / 1024)));
    emit ready(clip, frame);
}

void ThumbnailScheduler::clipFailed(qint64 clip, const QString&)
{
    m_failedClips.insert(clip);  // not retried on every scroll (the freedesktop fail/ folder)
}

void ThumbnailScheduler::unavailable(const QString&)
{
    m_available = false;
}

}  // namespace keypose::ui
