// Hover playback (issue 17, Mixamo-style): while the pointer is on a tile, the clip's motion at
// real speed, drawn off the UI thread by a ThumbnailWorker (the strip's worker: its own GL
// context and thread, fed one motion row per frame, the latest request replacing what waits).
// The clip is read on a pool thread. Every play() and stop() bumps a generation carried by
// each job: a frame rendered for an earlier generation is dropped when it arrives, so after
// stop() (the pointer left) no frame reaches the tile. docs/library_ui.md, "Hover playback".
#pragma once

#include "core/model/clip.h"

#include <QElapsedTimer>
#include <QImage>
#include <QObject>
#include <QSize>
#include <QString>
#include <QTimer>
#include <memory>

namespace keypose::ui {

struct ThumbnailScene;
class ThumbnailWorker;

class HoverPlayer : public QObject {
    Q_OBJECT
public:
    explicit HoverPlayer(QObject* parent = nullptr);
    ~HoverPlayer() override;

    // Plays the clip at `path` (read on a pool thread, drawn upright as the thumbnails are)
    // in `pixels`-sized frames from its first frame; another clip playing stops first.
    void play(qint64 clip, const QString& path, QSize pixels);
    // At once: the timer stops, what waits for the worker is dropped, the frame shown goes.
    void stop();
    qint64 clip() const { return m_clip; } // -1 when stopped
    bool isPlaying() const { return m_clip >= 0; }
    const QImage& image() const { return m_image; } // the last frame delivered; null until one
    int frame() const { return m_frame; }           // its frame number, -1 when none
    // Counters since the last play() (tests and bench/): frames handed to the tile, frames that
    // arrived for an earlier generation and were dropped.
    int delivered() const { return m_delivered; }
    int dropped() const { return m_dropped; }
    quint64 generation() const { return m_generation; }
    bool failed() const { return m_failed; } // no OpenGL: the tiles keep stepping keyposes

signals:
    void frameReady(qint64 clip, int frame);

private:
    void tick();
    void onRendered(quint64 ticket, int frame, const QImage& image);

    std::unique_ptr<ThumbnailWorker> m_worker;
    QTimer m_timer;
    QElapsedTimer m_clock;
    qint64 m_clip = -1;
    QSize m_pixels;
    quint64 m_generation = 0;
    std::shared_ptr<const Clip> m_motion; // the clip being played (upright)
    std::shared_ptr<const ThumbnailScene> m_scene;
    QImage m_image;
    int m_frame = -1;
    int m_asked = -1; // the frame last handed to the worker
    int m_delivered = 0;
    int m_dropped = 0;
    bool m_failed = false;
};

} // namespace keypose::ui
