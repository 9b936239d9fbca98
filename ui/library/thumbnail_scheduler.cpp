#include "ui/library/thumbnail_scheduler.h"

#include "core/formats/clip_loader.h"
#include "core/kinematics/upright.h"
#include "ui/export/thumbnail_renderer.h"

#include <QBuffer>
#include <QThread>
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>

namespace keypose::ui {

namespace {

constexpr int kSmallRender = 160;
constexpr int kLargeRender = 320;

quint64 cacheKey(std::int64_t clip, int frame)
{
    return (quint64(clip) << 24) | quint64(frame & 0xffffff);
}

}  // namespace

// What the workers share: the queue (most urgent first), the counters.
struct ThumbnailScheduler::Shared {
    std::mutex mutex;
    std::condition_variable wake;
    std::deque<ThumbnailKey> queue;
    // The size wanted now (setSizes() changes it; a worker reads it as it takes keys).
    int renderSize = 0;
    QSize pixels;  // display size in device pixels
    int generation = 0;
    int busy = 0;  // workers between taking keys and delivering them
    bool stop = false;
    std::atomic<int> rendered {0};
    std::atomic<int> cached {0};
};

struct ThumbnailScheduler::Worker {
    ThumbnailScheduler* owner;
    Shared* shared;
    Source source;
    QThread* thread = nullptr;

    // Worker-thread state: each worker its own renderer (GL context) and last clip read.
    std::unique_ptr<ThumbnailRenderer> renderer;
    std::int64_t clipId = -1;
    std::shared_ptr<Clip> clip;

    void run()
    {
        // Below the UI's priority: the window stays responsive while the cache fills.
        QThread::currentThread()->setPriority(QThread::LowPriority);
        bool gl = true;
        while (true) {
            // The most urgent key, and the keys right behind it of the same clip: one worker
            // reads a clip once for all of its tiles in a row; the others go on to the next.
            std::vector<ThumbnailKey> keys;
            Size size;
            {
                std::unique_lock lock(shared->mutex);
                shared->wake.wait(lock, [&] { return shared->stop || !shared->queue.empty(); });
                if (shared->stop)
                    break;
                do {
                    keys.push_back(shared->queue.front());
                    shared->queue.pop_front();
                    if (source.taken)
                        source.taken(keys.back().clip, keys.back().frame);
                } while (!shared->queue.empty() && shared->queue.front().clip == keys[0].clip);
                ++shared->busy;
                size = {shared->renderSize, shared->pixels, shared->generation};
            }
            for (const ThumbnailKey& key : keys)
                make(key, size, gl);
            bool idle;
            {
                std::lock_guard lock(shared->mutex);
                idle = --shared->busy == 0 && shared->queue.empty();
            }
            if (idle)
                QMetaObject::invokeMethod(owner, [o = owner] { emit o->idle(); },
                                          Qt::QueuedConnection);
        }
        renderer.reset();  // its GL context belongs to this thread
        clip.reset();
    }

    struct Size {
        int render = 0;
        QSize pixels;
        int generation = 0;
    };

    QImage stored(ThumbnailKey key, int renderSize)
    {
        QImage image;
        if (source.load)
            if (std::optional<QByteArray> png = source.load(key.clip, key.frame, renderSize))
                image.loadFromData(*png, "PNG");
        return image;
    }

    void deliver(ThumbnailKey key, const Size& size, const QImage& image)
    {
        const QImage shown = image.scaled(size.pixels, Qt::KeepAspectRatio,
                                          Qt::SmoothTransformation);
        QMetaObject::invokeMethod(owner, [o = owner, key, g = size.generation, shown] {
            o->deliver(key.clip, key.frame, g, shown);
        }, Qt::QueuedConnection);
    }

    void make(ThumbnailKey key, const Size& size, bool& gl)
    {
        QImage image = stored(key, size.render);
        // Not stored at this size (the tile size changed): a stored large one scales down as
        // well as a render would; a small one is shown scaled up while the large one renders.
        if (image.isNull() && size.render == kSmallRender)
            image = stored(key, kLargeRender);
        if (!image.isNull()) {
            ++shared->cached;
        } else if (gl) {
            if (size.render == kLargeRender)
                if (const QImage nearest = stored(key, kSmallRender); !nearest.isNull())
                    deliver(key, size, nearest);
            image = render(key, size.render, gl);
        }
        if (!image.isNull())
            deliver(key, size, image);
    }

    QImage render(ThumbnailKey key, int renderSize, bool& gl)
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
        ++shared->rendered;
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
                                       qreal devicePixelRatio, QObject* parent, int workers)
    : QObject(parent)
    , m_renderSize(renderSize)
    , m_displaySize(displaySize)
    , m_dpr(devicePixelRatio)
    , m_shared(std::make_unique<Shared>())
{
    // 128 MB of display pixmaps (about 1,500 at 2× of 76 px); the rest is one cache read away.
    m_pixmaps = std::make_unique<QCache<quint64, QPixmap>>(128 * 1024);
    m_previous = std::make_unique<QCache<quint64, QPixmap>>(64 * 1024);
    m_shared->renderSize = renderSize;
    m_shared->pixels = (QSizeF(displaySize) * devicePixelRatio).toSize();
    if (workers <= 0)
        workers = std::clamp(QThread::idealThreadCount(), 1, kDefaultWorkers);
    for (int i = 0; i < workers; ++i) {
        auto w = std::make_unique<Worker>();
        w->owner = this;
        w->shared = m_shared.get();
        w->source = source;  // each worker calls its own copy (the functions are thread-safe)
        Worker* raw = w.get();
        w->thread = QThread::create([raw] { raw->run(); });
        w->thread->setObjectName(QStringLiteral("keypose-thumbnails-%1").arg(i + 1));
        m_workers.push_back(std::move(w));
    }
    for (auto& w : m_workers)
        w->thread->start();
}

ThumbnailScheduler::~ThumbnailScheduler()
{
    {
        std::lock_guard lock(m_shared->mutex);
        m_shared->stop = true;
        m_shared->queue.clear();
    }
    m_shared->wake.notify_all();
    for (auto& w : m_workers) {
        w->thread->wait();
        delete w->thread;
    }
}

void ThumbnailScheduler::request(const std::vector<ThumbnailKey>& wanted)
{
    std::deque<ThumbnailKey> queue;
    QSet<quint64> seen;
    for (const ThumbnailKey& k : wanted) {
        const quint64 key = cacheKey(k.clip, k.frame);
        if (m_pixmaps->contains(key) || m_failedClips.contains(k.clip) || seen.contains(key))
            continue;
        seen.insert(key);
        queue.push_back(k);
    }
    {
        std::lock_guard lock(m_shared->mutex);
        m_shared->queue = std::move(queue);
    }
    m_shared->wake.notify_all();
}

const QPixmap* ThumbnailScheduler::find(ThumbnailKey key) const
{
    return m_pixmaps->object(cacheKey(key.clip, key.frame));
}

const QPixmap* ThumbnailScheduler::findNearest(ThumbnailKey key) const
{
    const quint64 k = cacheKey(key.clip, key.frame);
    const QPixmap* p = m_pixmaps->object(k);
    return p ? p : m_previous->object(k);
}

int ThumbnailScheduler::renderSizeFor(int shownPixels, qreal devicePixelRatio)
{
    return shownPixels * devicePixelRatio <= kSmallRender ? kSmallRender : kLargeRender;
}

void ThumbnailScheduler::setSizes(int renderSize, QSize displaySize)
{
    if (renderSize == m_renderSize && displaySize == m_displaySize)
        return;
    m_renderSize = renderSize;
    m_displaySize = displaySize;
    ++m_generation;
    // What the old size showed stays for findNearest(); the size before that is dropped.
    std::swap(m_previous, m_pixmaps);
    m_pixmaps->clear();
    std::lock_guard lock(m_shared->mutex);
    m_shared->queue.clear();
    m_shared->renderSize = renderSize;
    m_shared->pixels = (QSizeF(displaySize) * m_dpr).toSize();
    m_shared->generation = m_generation;
}

void ThumbnailScheduler::forget(std::int64_t clip)
{
    m_failedClips.remove(clip);
    for (QCache<quint64, QPixmap>* cache : {m_pixmaps.get(), m_previous.get()}) {
        const QList<quint64> keys = cache->keys();
        for (quint64 k : keys)
            if (qint64(k >> 24) == clip)
                cache->remove(k);
    }
}

int ThumbnailScheduler::queued() const
{
    std::lock_guard lock(m_shared->mutex);
    return int(m_shared->queue.size());
}

int ThumbnailScheduler::renderedCount() const { return m_shared->rendered; }
int ThumbnailScheduler::cachedCount() const { return m_shared->cached; }
int ThumbnailScheduler::workerCount() const { return int(m_workers.size()); }

void ThumbnailScheduler::deliver(qint64 clip, int frame, int generation, const QImage& image)
{
    if (generation != m_generation)
        return;  // made for the size shown before
    auto* pixmap = new QPixmap(QPixmap::fromImage(image));
    pixmap->setDevicePixelRatio(m_dpr);
    m_pixmaps->insert(cacheKey(clip, frame), pixmap,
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
