#include "ui/views/time_plot.h"

#include <QTimer>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <utility>

namespace keypose::ui {

TimePlot::TimePlot(QWidget* parent) : QCustomPlot(parent)
{
    axisRect()->setAutoMargins(QCP::msTop | QCP::msBottom);
    axisRect()->setMargins(QMargins(kLeftMargin, 0, kRightMargin, 0));
    // No QCustomPlot range interaction: the wheel and drags ask TimeAxisGroup (one window).
    setInteractions({});
    setNoAntialiasingOnDrag(true);

    addLayer(QStringLiteral("cursor"), layer(QStringLiteral("main")), QCustomPlot::limAbove);
    m_cursorLayer = layer(QStringLiteral("cursor"));
    m_cursorLayer->setMode(QCPLayer::lmBuffered);
    m_cursor = new QCPItemStraightLine(this);
    m_cursor->setLayer(m_cursorLayer);
    m_cursor->setClipToAxisRect(true);
    for (QCPItemPosition* p : {m_cursor->point1, m_cursor->point2}) {
        p->setTypeX(QCPItemPosition::ptPlotCoords);
        p->setTypeY(QCPItemPosition::ptAxisRectRatio);
    }
    m_cursor->point1->setCoords(0.0, 0.0);
    m_cursor->point2->setCoords(0.0, 1.0);
    m_cursor->setSelectable(false);
    applyPalette();
}

void TimePlot::setCursorTime(double seconds)
{
    m_cursorTime = seconds;
    m_cursor->point1->setCoords(seconds, 0.0);
    m_cursor->point2->setCoords(seconds, 1.0);
    m_cursorLayer->replot();
}

void TimePlot::applyPalette()
{
    const QPalette pal = palette();
    setBackground(pal.base());
    axisRect()->setBackground(pal.base());
    const QColor text = pal.color(QPalette::Text);
    QColor grid = text;
    grid.setAlphaF(0.12);
    for (QCPAxis* axis : axisRect()->axes()) {
        axis->setBasePen(QPen(text, 1));
        axis->setTickPen(QPen(text, 1));
        axis->setSubTickPen(QPen(text, 1));
        axis->setTickLabelColor(text);
        axis->setLabelColor(text);
        axis->grid()->setPen(QPen(grid, 1, Qt::DotLine));
        axis->grid()->setZeroLinePen(Qt::NoPen);
    }
    QColor cursor = pal.color(QPalette::Highlight);
    m_cursor->setPen(QPen(cursor, 1.5));
    legend->setBrush(pal.base());
    legend->setTextColor(text);
    legend->setBorderPen(QPen(grid, 1));
}

void TimePlot::changeEvent(QEvent* event)
{
    if (event->type() == QEvent::PaletteChange) {
        applyPalette();
        queueReplot(this);
    }
    QCustomPlot::changeEvent(event);
}

void TimePlot::mousePressEvent(QMouseEvent* event)
{
    if (event->button() == Qt::LeftButton && axisRect()->rect().contains(event->pos())) {
        m_seeking = true;
        emit seekRequested(xAxis->pixelToCoord(event->position().x()));
        event->accept();
        return;
    }
    if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
        m_panning = true;
        m_panLastX = event->pos().x();
        setCursor(Qt::ClosedHandCursor);
        event->accept();
        return;
    }
    QCustomPlot::mousePressEvent(event);
}

void TimePlot::mouseMoveEvent(QMouseEvent* event)
{
    if (m_seeking) {
        emit seekRequested(xAxis->pixelToCoord(event->position().x()));
        return;
    }
    if (m_panning) {
        // The clip moves with the pointer: a drag to the right shows earlier time.
        const double perPixel = xAxis->range().size() / std::max(1, axisRect()->width());
        const int dx = event->pos().x() - std::exchange(m_panLastX, event->pos().x());
        if (dx != 0)
            emit panRequested(-dx * perPixel);
        return;
    }
    QCustomPlot::mouseMoveEvent(event);
}

void TimePlot::mouseReleaseEvent(QMouseEvent* event)
{
    if (m_seeking || m_panning) {
        m_seeking = m_panning = false;
        unsetCursor();
        return;
    }
    QCustomPlot::mouseReleaseEvent(event);
}

void TimePlot::mouseDoubleClickEvent(QMouseEvent* event)
{
    emit fitAllRequested();
    event->accept();
}

void TimePlot::wheelEvent(QWheelEvent* event)
{
    const TimeWheel wheel = readTimeWheel(event);
    if (wheel.pan != 0.0)
        emit panRequested(wheel.pan * xAxis->range().size());
    else if (wheel.zoom != 1.0)
        emit zoomRequested(xAxis->pixelToCoord(event->position().x()), wheel.zoom);
    event->accept();
}

TimeWheel readTimeWheel(const QWheelEvent* event)
{
    // One notch is 120 eighths of a degree; touchpads send fractions of it.
    constexpr double kZoomPerNotch = 1.25, kPanPerNotch = 0.1;
    const QPoint d = event->angleDelta();
    TimeWheel w;
    const bool shift = event->modifiers() & Qt::ShiftModifier;
    if (shift || std::abs(d.x()) > std::abs(d.y())) {
        // Shift+wheel: Qt swaps the axes on some platforms; take whichever moved.
        const int delta = std::abs(d.x()) > std::abs(d.y()) ? -d.x() : -d.y();
        w.pan = kPanPerNotch * delta / 120.0;
    } else if (d.y() != 0) {
        w.zoom = std::pow(kZoomPerNotch, d.y() / 120.0);
    }
    return w;
}

TimeAxisGroup::TimeAxisGroup(QObject* parent) : QObject(parent) {}

void TimeAxisGroup::addPlot(TimePlot* plot)
{
    m_plots.push_back(plot);
    plot->xAxis->setRange(range());
    connect(plot->xAxis, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this,
            &TimeAxisGroup::setRange);
    connect(plot, &TimePlot::fitAllRequested, this, &TimeAxisGroup::fitAll);
    connect(plot, &TimePlot::zoomRequested, this, &TimeAxisGroup::zoomAbout);
    connect(plot, &TimePlot::panRequested, this, &TimeAxisGroup::panBy);
}

void TimeAxisGroup::setClip(double seconds, double fps)
{
    const bool followed = m_window.follow;
    m_window.setClip(seconds, fps);
    apply();
    if (!followed)
        emit followChanged(true);
}

void TimeAxisGroup::apply()
{
    const QCPRange r = range();
    m_updating = true;
    for (TimePlot* plot : m_plots) {
        if (plot->xAxis->range() != r)
            plot->xAxis->setRange(r);
        queueReplot(plot);
    }
    m_updating = false;
    emit rangeChanged(r);
}

void TimeAxisGroup::setRange(const QCPRange& range)
{
    if (m_updating)
        return;
    m_window.set(range.lower, range.upper);
    apply();
}

void TimeAxisGroup::fitAll()
{
    m_window.fitAll();
    apply();
}

void TimeAxisGroup::zoom(double factor)
{
    const double at = m_window.contains(m_playhead) ? m_playhead
                                                    : 0.5 * (m_window.lower + m_window.upper);
    zoomAbout(at, factor);
}

void TimeAxisGroup::zoomAbout(double seconds, double factor)
{
    const TimeWindow before = m_window;
    m_window.zoomAbout(seconds, factor);
    if (m_window.lower != before.lower || m_window.upper != before.upper)
        apply();
}

void TimeAxisGroup::panBy(double seconds)
{
    const TimeWindow before = m_window;
    m_window.panBy(seconds);
    if (before.follow)
        emit followChanged(false);
    if (m_window.lower != before.lower)
        apply();
}

void TimeAxisGroup::centreOn(double seconds)
{
    panBy(seconds - 0.5 * (m_window.lower + m_window.upper));
}

void TimeAxisGroup::setFollow(bool on)
{
    if (m_window.follow == on)
        return;
    m_window.follow = on;
    emit followChanged(on);
    if (on && m_window.reveal(m_playhead))
        apply();
}

void TimeAxisGroup::showPlayhead(double seconds, bool playing)
{
    m_playhead = seconds;
    const bool moved = playing ? m_window.keepInside(seconds) : m_window.reveal(seconds);
    if (moved)
        apply();
}

void queueReplot(QCustomPlot* plot)
{
    static const char* kPending = "keyposeReplotPending";
    if (plot->property(kPending).toBool())
        return;
    plot->setProperty(kPending, true);
    QTimer::singleShot(0, plot, [plot] {
        plot->setProperty(kPending, false);
        plot->replot(QCustomPlot::rpQueuedRefresh);
    });
}

void decimateMinMax(const double* v, int n, int first, double fps, const QCPRange& range,
                    int columns, QVector<double>& t, QVector<double>& y)
{
    t.clear();
    y.clear();
    if (n <= 0 || !(fps > 0) || columns <= 0 || range.size() <= 0)
        return;
    const double t0 = first / fps, dt = 1.0 / fps;
    // One sample either side of the range (the last before it, the first after it), so the
    // line runs to the edges. Estimated from the times, then settled on the samples' own.
    const auto time = [&](int i) { return (first + i) / fps; };
    int n0 = std::clamp(int(std::ceil((range.lower - t0) / dt)) - 1, 0, n - 1);
    while (n0 > 0 && time(n0) >= range.lower)
        --n0;
    while (n0 + 1 < n && time(n0 + 1) < range.lower)
        ++n0;
    int n1 = std::clamp(int(std::floor((range.upper - t0) / dt)) + 1, 0, n - 1);
    while (n1 + 1 < n && time(n1) <= range.upper)
        ++n1;
    while (n1 > 0 && time(n1 - 1) > range.upper)
        --n1;
    if (n1 < n0)
        return;
    const int count = n1 - n0 + 1;
    if (count <= 2 * columns) {
        t.reserve(count);
        y.reserve(count);
        for (int i = n0; i <= n1; ++i) {
            t.push_back(time(i));
            y.push_back(v[i]);
        }
        return;
    }
    t.reserve(2 * columns + 4);
    y.reserve(2 * columns + 4);
    const auto add = [&](int i) {
        t.push_back(time(i));
        y.push_back(v[i]);
    };
    const double w = range.size() / columns;
    int i = n0;
    if (time(i) < range.lower)
        add(i++); // the one before the range
    for (int c = 0; c < columns && i <= n1; ++c) {
        // Samples whose time falls in [lower + c·w, lower + (c+1)·w).
        const double end = range.lower + (c + 1) * w;
        int lo = i, hi = i, last = i;
        for (; i <= n1 && (time(i) < end || c == columns - 1); ++i) {
            if (time(i) > range.upper)
                break;
            if (v[i] < v[lo])
                lo = i;
            if (v[i] > v[hi])
                hi = i;
            last = i;
        }
        if (last < lo || i == lo)
            continue; // an empty column
        add(std::min(lo, hi));
        if (hi != lo)
            add(std::max(lo, hi));
    }
    if (i <= n1)
        add(i); // the one after the range
}

int SpacedTicker::axisLength(const QCPAxis* axis)
{
    const QCPAxisRect* rect = axis->axisRect();
    return axis->orientation() == Qt::Vertical ? rect->height() : rect->width();
}

double SpacedTicker::getTickStep(const QCPRange& range)
{
    const double step = QCPAxisTicker::getTickStep(range);
    m_length = axisLength(m_axis);
    if (m_length <= 0 || !(range.size() > 0))
        return step;
    const QFontMetrics metrics(m_axis->tickLabelFont());
    const int label = m_axis->orientation() == Qt::Vertical
        ? metrics.height()
        : metrics.horizontalAdvance(QStringLiteral("-0.000"));
    const double least = range.size() * (label + kLabelGap) / m_length;
    if (step >= least)
        return step;
    // The smallest readable step (1, 2, 2.5 or 5 times a power of ten) at least `least`.
    const double power = std::pow(10.0, std::floor(std::log10(least)));
    for (double m : { 1.0, 2.0, 2.5, 5.0, 10.0 })
        if (m * power >= least * (1 - 1e-9))
            return m * power;
    return 10.0 * power;
}

void installSpacedTicker(QCustomPlot* plot, QCPAxis* axis)
{
    auto ticker = QSharedPointer<SpacedTicker>::create(axis);
    axis->setTicker(ticker);
    QObject::connect(plot, &QCustomPlot::afterLayout, plot, [plot, axis, t = ticker] {
        if (t->lengthUsed() != SpacedTicker::axisLength(axis))
            queueReplot(plot); // the ticks were made for the previous layout's length
    });
}

QCPColorGradient viridisGradient()
{
    QCPColorGradient g;
    g.clearColorStops();
    const char* stops[] = {"#440154", "#472c7a", "#3b518b", "#2c718e", "#21908d",
                           "#27ad81", "#5cc863", "#aadc32", "#fde725"};
    for (int i = 0; i < 9; ++i)
        g.setColorStopAt(i / 8.0, QColor(stops[i]));
    g.setColorInterpolation(QCPColorGradient::ciRGB);
    g.setLevelCount(256);
    return g;
}

}  // namespace keypose::ui
