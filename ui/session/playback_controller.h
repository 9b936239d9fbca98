// Playback: the current frame, the timer, the rate, loop, stepping and previous / next keypose.
// The position advances by elapsed wall time × fps × rate (QElapsedTimer); the 8 ms timer only
// sets the redraw rate, so slow paints drop frames instead of slowing the clip.
#pragma once

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

namespace keypose::ui {

class KeyposeDocument;

class PlaybackController : public QObject {
    Q_OBJECT
public:
    static constexpr double kRates[] = { 0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 4.0 };

    explicit PlaybackController(KeyposeDocument* document, QObject* parent = nullptr);

    int frame() const { return m_frame; }
    bool isPlaying() const { return m_timer.isActive(); }
    double rate() const { return m_rate; }
    bool loops() const { return m_loop; }
    // A new clip: stops and forgets the frame, so the next seek always reports.
    void resetForNewClip();

public slots:
    void seekFrame(int frame);
    void seekTime(double seconds);
    void setPlaying(bool on);
    void togglePlaying() { setPlaying(!isPlaying()); }
    void setRate(double factor); // clamped to 0.1–4
    void faster();
    void slower();
    void setLoop(bool on) { m_loop = on; }
    void step(int frames); // stops, then moves
    void jumpKeypose(int direction);
    void goStart() { seekFrame(0); }
    void goEnd();

signals:
    void frameChanged(int frame);
    void playingChanged(bool playing);
    void rateChanged(double rate);

private:
    void tick();
    int lastFrame() const;
    double fps() const;

    KeyposeDocument* m_document;
    QTimer m_timer;
    QElapsedTimer m_clock;
    double m_origin = 0.0; // fractional frame at m_clock's start
    double m_rate = 1.0;
    bool m_loop = true;
    bool m_ticking = false;
    int m_frame = 0;
};

} // namespace keypose::ui
