#include "ui/session/playback_controller.h"

#include "ui/models/keypose_document.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace keypose::ui {

PlaybackController::PlaybackController(KeyposeDocument* document, QObject* parent)
    : QObject(parent)
    , m_document(document)
{
    m_timer.setTimerType(Qt::PreciseTimer);
    m_timer.setInterval(8); // redraw rate only; the position comes from the wall clock
    connect(&m_timer, &QTimer::timeout, this, &PlaybackController::tick);
}

int PlaybackController::lastFrame() const
{
    const Clip* clip = m_document->clip();
    return clip ? std::max(0, int(clip->motion.frameCount()) - 1) : 0;
}

double PlaybackController::fps() const
{
    const Clip* clip = m_document->clip();
    return clip ? clip->motion.fps() : 0.0;
}

void PlaybackController::resetForNewClip()
{
    setPlaying(false);
    m_frame = -1;
}

void PlaybackController::seekFrame(int frame)
{
    if (!m_document->clip())
        return;
    frame = std::clamp(frame, 0, lastFrame());
    if (m_timer.isActive() && !m_ticking) {
        // Seeking while playing continues from the new place.
        m_origin = frame;
        m_clock.restart();
    }
    if (frame == m_frame)
        return;
    m_frame = frame;
    emit frameChanged(frame);
}

void PlaybackController::seekTime(double seconds)
{
    if (const Analysis* a = m_document->analysis())
        seekFrame(int(std::lround(seconds * a->fps)));
}

void PlaybackController::setPlaying(bool on)
{
    if (on == m_timer.isActive())
        return;
    if (on) {
        if (!m_document->clip())
            return;
        if (m_frame >= lastFrame())
            seekFrame(0);
        m_origin = m_frame;
        m_clock.start();
        m_timer.start();
    } else {
        m_timer.stop();
    }
    emit playingChanged(on);
}

void PlaybackController::setRate(double factor)
{
    factor = std::clamp(factor, 0.1, 4.0);
    if (m_timer.isActive()) // rebase so the position does not jump when the rate changes
        m_origin += m_clock.restart() / 1000.0 * fps() * m_rate;
    m_rate = factor;
    emit rateChanged(factor);
}

void PlaybackController::faster()
{
    for (double r : kRates)
        if (r > m_rate + 1e-9)
            return setRate(r);
}

void PlaybackController::slower()
{
    for (auto it = std::rbegin(kRates); it != std::rend(kRates); ++it)
        if (*it < m_rate - 1e-9)
            return setRate(*it);
}

void PlaybackController::step(int frames)
{
    setPlaying(false);
    seekFrame(m_frame + frames);
}

void PlaybackController::goEnd()
{
    seekFrame(lastFrame());
}

void PlaybackController::jumpKeypose(int direction)
{
    const std::vector<int>& keys = m_document->keyposes();
    if (keys.empty())
        return;
    setPlaying(false);
    if (direction > 0) {
        auto it = std::upper_bound(keys.begin(), keys.end(), m_frame);
        seekFrame(it != keys.end() ? *it : keys.front());
    } else {
        auto it = std::lower_bound(keys.begin(), keys.end(), m_frame);
        seekFrame(it != keys.begin() ? *std::prev(it) : keys.back());
    }
}

void PlaybackController::tick()
{
    if (!m_document->clip())
        return setPlaying(false);
    const int count = lastFrame() + 1;
    double position = m_origin + m_clock.elapsed() / 1000.0 * fps() * m_rate;
    if (position > count - 1) {
        if (m_loop) {
            position = std::fmod(position, double(count));
            m_origin = position;
            m_clock.restart();
        } else {
            seekFrame(count - 1);
            setPlaying(false);
            return;
        }
    }
    m_ticking = true; // the clock is the source of truth: seekFrame must not rebase it
    seekFrame(int(std::floor(position)));
    m_ticking = false;
}

} // namespace keypose::ui
