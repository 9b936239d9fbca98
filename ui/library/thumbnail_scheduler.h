// Keypose thumbnails for the library grid, made off the UI thread: worker threads (two by
// default), each with its own ThumbnailRenderer (offscreen GL context), take from one queue
// that the grid replaces as it scrolls — the visible tiles first, then the next pages
// (Dolphin's order); a worker takes the keys of one clip in a row together (one read). Each
// thumbnail is looked up in the cache database first, else the clip is read and the pose
// rendered and the PNG stored back. The UI thread keeps a bounded in-memory cache of
// display-size pixmaps.
#pragma once

#include <QCache>
#include <QImage>
#include <QObject>
#include <QPixmap>
#include <QSet>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace keypose::ui {

struct ThumbnailKey {
    std::int64_t clip = 0;
    int frame = 0;
    bool operator==(const ThumbnailKey&) const = default;
};

class ThumbnailScheduler : public QObject {
    Q_OBJECT
public:
    // Where thumbnails come from and go; every function is called on the worker thread.
    struct Source {
        std::function<QString(std::int64_t clip)> clipPath;  // absolute; empty: unknown clip
        std::function<std::optional<QByteArray>(std::int64_t clip, int frame, int size)> load;
        std::function<void(std::int64_t clip, int frame, int size, const QByteArray& png)> store;
        // Optional: each key as a worker takes it off the queue, in queue order (called with
        // the queue locked: it must not call the scheduler).
        std::function<void(std::int64_t clip, int frame)> taken;
    };

    static constexpr int kDefaultWorkers = 2;
    // `renderSize`: the stored (and rendered) size in pixels; `displaySize`: what tiles draw.
    // `workers` <= 0: kDefaultWorkers, at most one per core.
    // The two render buckets: 160 px for up to 160 device pixels shown, else 320.
    static int renderSizeFor(int shownPixels, qreal devicePixelRatio);
    ThumbnailScheduler(Source source, int renderSize, QSize displaySize, qreal devicePixelRatio,
                       QObject* parent = nullptr, int workers = 0);
    ~ThumbnailScheduler() override;  // stops the workers after their current thumbnails

    // What is wanted now, most urgent first; replaces what is still queued. Thumbnails already
    // in memory or known to fail are left out.
    void request(const std::vector<ThumbnailKey>& wanted);
    // The display pixmap, or nullptr until it is ready (the tile draws a placeholder).
    const QPixmap* find(ThumbnailKey key) const;
    // find(), else the pixmap of the size shown before the last setSizes() (the tile scales it
    // while the new size is made), else nullptr.
    const QPixmap* findNearest(ThumbnailKey key) const;
    // New tile size: what is queued is dropped (the grid asks again), pixmaps made for the old
    // size stay available through findNearest() until the new ones arrive. With the two
    // buckets of renderSizeFor(), a worker that finds no stored thumbnail of the size asked
    // takes the other: a large one scaled down (no render), a small one scaled up shown first
    // while the large one renders.
    void setSizes(int renderSize, QSize displaySize);
    bool failed(std::int64_t clip) const { return m_failedClips.contains(clip); }
    // The clip changed on disk (re-analysed): its pixmaps are dropped from memory.
    void forget(std::int64_t clip);

    int renderSize() const { return m_renderSize; }
    QSize displaySize() const { return m_displaySize; }
    // False once the worker found no offscreen GL; tiles keep their placeholders.
    bool available() const { return m_available; }
    int queued() const;
    // Worker counters, for the benchmark: thumbnails rendered / taken from the cache database.
    int renderedCount() const;
    int cachedCount() const;
    int workerCount() const;

signals:
    void ready(qint64 clip, int frame);
    void idle();  // the queue ran empty and every worker delivered what it took

private:
    struct Shared;
    struct Worker;
    void deliver(qint64 clip, int frame, int generation, const QImage& image);
    void clipFailed(qint64 clip, const QString& error);
    void unavailable(const QString& error);

    int m_renderSize;
    QSize m_displaySize;
    qreal m_dpr;
    bool m_available = true;
    int m_generation = 0;  // bumped by setSizes(): late deliveries of an old size are dropped
    std::unique_ptr<QCache<quint64, QPixmap>> m_pixmaps;   // cost: kilobytes
    std::unique_ptr<QCache<quint64, QPixmap>> m_previous;  // the size shown before
    QSet<qint64> m_failedClips;
    std::unique_ptr<Shared> m_shared;
    std::vector<std::unique_ptr<Worker>> m_workers;
};

}  // namespace keypose::ui
