#include "ui/views/time_overview.h"

#include "ui/models/keypose_document.h"
#include "ui/views/time_plot.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <vector>

namespace keypose::ui {

TimeOverview::TimeOverview(KeyposeDocument* document, QWidget* parent)
    : QWidget(parent), m_document(document)
{
    setObjectName(QStringLiteral("timeOverview"));
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    setFixedHeight(kHeight);
    setCursor(Qt::OpenHandCursor);
    setToolTip(tr("The whole clip: the marked span is what the panes below show. Drag to move "
                  "it, wheel to zoom, \\ to fit all"));
    connect(document, &KeyposeDocument::analysisChanged, this, [this] {
        rebuildBand();
        update();
    });
    connect(document, &KeyposeDocument::editsChanged, this, qOverload<>(&QWidget::update));
}

double TimeOverview::duration() const
{
    const Analysis* a = m_document->analysis();
    return a && a->fps > 0 ? std::max(1, a->frames - 1) / a->fps : 1.0;
}

double TimeOverview::xOf(double seconds) const
{
    const double w = width() - TimePlot::kLeftMargin - TimePlot::kRightMargin;
    return TimePlot::kLeftMargin + seconds / duration() * w;
}

double TimeOverview::timeAt(double x) const
{
    const double w = std::max(1, width() - TimePlot::kLeftMargin - TimePlot::kRightMargin);
    return (x - TimePlot::kLeftMargin) / w * duration();
}

void TimeOverview::setSpan(double lower, double upper)
{
    if (lower == m_lower && upper == m_upper)
        return;
    m_lower = lower;
    m_upper = upper;
    update();
}

void TimeOverview::setCursorTime(double seconds)
{
    if (seconds == m_cursor)
        return;
    const int oldX = int(xOf(m_cursor)), newX = int(xOf(seconds));
    m_cursor = seconds;
    if (oldX != newX) { // an hour across 1,500 px: most frames do not move the line
        update(QRect(oldX - 3, 0, 6, height()));
        update(QRect(newX - 3, 0, 6, height()));
    }
}

void TimeOverview::resizeEvent(QResizeEvent* event)
{
    rebuildBand();
    QWidget::resizeEvent(event);
}

void TimeOverview::rebuildBand()
{
    m_bandLow.clear();
    m_bandHigh.clear();
    const Analysis* a = m_document->analysis();
    const int columns = width() - TimePlot::kLeftMargin - TimePlot::kRightMargin;
    if (!a || columns <= 0 || a->speed.size() == 0)
        return;
    // decimateMinMax over the whole clip gives each column's minimum and maximum in time order.
    QVector<double> t, v;
    const double d = duration();
    decimateMinMax(a->speed.data(), int(a->speed.size()), a->firstFrame, a->fps,
                   QCPRange(0.0, d), columns, t, v);
    m_bandTop = 1e-9;
    for (double y : v)
        m_bandTop = std::max(m_bandTop, y);
    m_bandLow.assign(size_t(columns), 2.0f);
    m_bandHigh.assign(size_t(columns), -1.0f);
    for (int i = 0; i < t.size(); ++i) {
        const int c = std::clamp(int(t[i] / d * columns), 0, columns - 1);
        const float y = float(std::max(0.0, v[i]) / m_bandTop);
        m_bandLow[size_t(c)] = std::min(m_bandLow[size_t(c)], y);
        m_bandHigh[size_t(c)] = std::max(m_bandHigh[size_t(c)], y);
    }
}

void TimeOverview::paintEvent(QPaintEvent*)
{
    QPainter p(this);
    const QPalette pal = palette();
    p.fillRect(rect(), pal.window());
    const int left = TimePlot::kLeftMargin, right = width() - TimePlot::kRightMargin;
    const int top = 3, bottom = height() - 3;
    p.fillRect(QRect(left, top, right - left, bottom - top), pal.base());
    QColor text = pal.color(QPalette::Text);
    QFont small = font();
    small.setPointSizeF(font().pointSizeF() * 0.8);
    p.setFont(small);
    QColor dim = text;
    dim.setAlphaF(0.55);
    p.setPen(dim);
    p.drawText(QRect(2, 0, left - 6, height()), Qt::AlignRight | Qt::AlignVCenter, tr("clip"));
    const Analysis* a = m_document->analysis();
    if (!a)
        return;
    // The speed band: one vertical line per column from its minimum to its maximum.
    QColor band = text;
    band.setAlphaF(0.28);
    p.setPen(QPen(band, 1));
    const double h = bottom - top;
    for (size_t c = 0; c < m_bandLow.size(); ++c) {
        if (m_bandHigh[c] < 0)
            continue;
        const double x = left + c + 0.5;
        p.drawLine(QPointF(x, bottom - m_bandLow[c] * h),
                   QPointF(x, bottom - m_bandHigh[c] * h - 0.5));
    }
    // Keyposes: a short tick at the top, one per pixel column, while they are on average at
    // least kMinKeyposeSpacing px apart (an hour's thousands would be one orange bar).
    p.setPen(QPen(keyposeColour(), 1));
    int lastColumn = -1;
    const double perKeypose
        = double(right - left) / std::max<size_t>(1, m_document->keyposes().size());
    for (int frame : m_document->keyposes()) {
        if (perKeypose < kMinKeyposeSpacing)
            break;
        const int x = int(std::floor(xOf(a->timeOf(frame))));
        if (x == lastColumn)
            continue;
        lastColumn = x;
        p.drawLine(QPointF(x + 0.5, top), QPointF(x + 0.5, top + 5));
    }
    // The visible span: the rest dimmed, the span framed in the highlight colour (at least 3 px
    // wide, so a 1-second window in an hour is still found).
    double x0 = std::clamp(xOf(m_lower), double(left), double(right));
    double x1 = std::clamp(xOf(m_upper), double(left), double(right));
    if (x1 - x0 < 3) {
        const double c = 0.5 * (x0 + x1);
        x0 = c - 1.5;
        x1 = c + 1.5;
    }
    QColor shade = pal.color(QPalette::Window);
    shade.setAlphaF(0.55);
    p.fillRect(QRectF(left, top, x0 - left, bottom - top), shade);
    p.fillRect(QRectF(x1, top, right - x1, bottom - top), shade);
    QColor frame = pal.color(QPalette::Highlight);
    p.setPen(QPen(frame, 1.5));
    QColor fill = frame;
    fill.setAlphaF(0.12);
    p.setBrush(fill);
    p.drawRect(QRectF(x0, top + 0.5, x1 - x0, bottom - top - 1));
    const double cx = xOf(m_cursor);
    p.setPen(QPen(frame, 1));
    p.drawLine(QPointF(cx, 0), QPointF(cx, height()));
}

void TimeOverview::mousePressEvent(QMouseEvent* event)
{
    if (event->button() != Qt::LeftButton)
        return;
    const double t = timeAt(event->position().x()), centre = 0.5 * (m_lower + m_upper);
    // A press inside the span grabs it where it was pressed; outside, the span jumps there.
    m_grab = t >= m_lower && t <= m_upper ? t - centre : 0.0;
    setCursor(Qt::ClosedHandCursor);
    if (m_grab == 0.0)
        emit centreRequested(t);
}

void TimeOverview::mouseMoveEvent(QMouseEvent* event)
{
    if (event->buttons() & Qt::LeftButton)
        emit centreRequested(timeAt(event->position().x()) - m_grab);
}

void TimeOverview::mouseReleaseEvent(QMouseEvent*)
{
    setCursor(Qt::OpenHandCursor);
}

void TimeOverview::wheelEvent(QWheelEvent* event)
{
    const TimeWheel wheel = readTimeWheel(event);
    if (wheel.pan != 0.0)
        emit panRequested(wheel.pan * (m_upper - m_lower));
    else if (wheel.zoom != 1.0)
        emit zoomRequested(timeAt(event->position().x()), wheel.zoom);
    event->accept();
}

} // namespace keypose::ui
