#include "ui/views/time_window.h"

#include <algorithm>
#include <cmath>

namespace keypose::ui {

void TimeWindow::setClip(double seconds, double framesPerSecond)
{
    duration = std::max(seconds, 1e-3);
    fps = framesPerSecond > 0 ? framesPerSecond : 120.0;
    follow = true;
    fitAll();
}

double TimeWindow::pad() const
{
    return std::min(kPadFraction * duration, kMaxPadSeconds);
}

double TimeWindow::minSpan() const
{
    return std::min(maxSpan(), std::max(kMinSpanSeconds, kMinSpanFrames / fps));
}

bool TimeWindow::showsAll() const
{
    const double eps = 1e-9 * std::max(1.0, duration);
    return lower <= fullLower() + eps && upper >= fullUpper() - eps;
}

void TimeWindow::fitAll()
{
    lower = fullLower();
    upper = fullUpper();
}

void TimeWindow::clampInside()
{
    const double s = std::clamp(span(), minSpan(), maxSpan());
    if (lower < fullLower())
        lower = fullLower();
    if (lower + s > fullUpper())
        lower = fullUpper() - s;
    upper = lower + s;
}

void TimeWindow::set(double from, double to)
{
    if (!std::isfinite(from) || !std::isfinite(to))
        return;
    if (to < from)
        std::swap(from, to);
    const double s = std::clamp(to - from, minSpan(), maxSpan());
    const double c = 0.5 * (from + to);
    lower = c - 0.5 * s;
    upper = c + 0.5 * s;
    clampInside();
}

void TimeWindow::zoomAbout(double t, double factor)
{
    if (!(factor > 0) || !std::isfinite(t))
        return;
    const double fraction = span() > 0 ? (t - lower) / span() : 0.5;
    const double s = std::clamp(span() / factor, minSpan(), maxSpan());
    // t keeps its fraction of the window: lower' + fraction · s' = t.
    lower = t - fraction * s;
    upper = lower + s;
    clampInside();
}

void TimeWindow::panBy(double seconds)
{
    if (!std::isfinite(seconds))
        return;
    follow = false;
    lower += seconds;
    upper += seconds;
    clampInside();
}

void TimeWindow::centreOn(double t)
{
    const double s = span();
    lower = t - 0.5 * s;
    upper = lower + s;
    clampInside();
}

bool TimeWindow::keepInside(double t)
{
    if (!follow || showsAll())
        return false;
    const double s = span(), before = lower;
    if (t > lower + kFollowEdge * s)
        lower = t - kFollowLead * s; // playing forward: the next page
    else if (t < lower + (1.0 - kFollowEdge) * s)
        lower = t - (1.0 - kFollowLead) * s; // backward (a step back, the loop to the start)
    else
        return false;
    upper = lower + s;
    clampInside();
    return lower != before;
}

bool TimeWindow::reveal(double t)
{
    if (contains(t))
        return false;
    centreOn(t);
    return true;
}

} // namespace keypose::ui
