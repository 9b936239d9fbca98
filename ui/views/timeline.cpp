#include "ui/views/timeline.h"

#include "ui/models/keypose_document.h"
#include "ui/views/time_plot.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>
#include <vector>

namespace keypose::ui {

Timeline::Timeline(KeyposeDocument* document, QWidget* parent)
    : QWidget(parent), m_document(document)
{
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    setMinimumHeight(30);
    setMaximumHeight(40);
    setCursor(Qt::PointingHandCursor);
    setToolTip(tr("Timeline: click or drag to seek; ▲ keyposes, | candidates"));
    auto repaint = [this] { update(); };
    connect(document, &KeyposeDocument::analysisChanged, this, repaint);
    connect(document, &KeyposeDocument::editsChanged, this, repaint);
}

void Timeline::setRange(double lower, double upper)
{
    m_lower = lower;
    m_upper = upper > lower ? upper : lower + 1e-3;
    update();
}

void Timeline::setCursorTime(double seconds)
{
    if (seconds == m_cursor)
        return;
    // Repaint only the strips around the old and new cursor positions.
    const int oldX = int(xOf(m_cursor));
    m_cursor = seconds;
    const int newX = int(xOf(m_cursor));
    update(QRect(oldX - 8, 0, 16, height()));
    update(QRect(newX - 8, 0, 16, height()));
}

double Timeline::xOf(double seconds) const
{
    const double w = width() - TimePlot::kLeftMargin - TimePlot::kRightMargin;
    return TimePlot::kLeftMargin + (seconds - m_lower) / (m_upper - m_lower) * w;
}

double Timeline::timeAt(double x) const
{
    const double w = std::max(1, width() - TimePlot::kLeftMargin - TimePlot::kRightMargin);
    return m_lower + (x - TimePlot::kLeftMargin) / w * (m_upper - m_lower);
}

void Timeline::paintEvent(QPaintEvent*)
{
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    const QPalette pal = palette();
    p.fillRect(rect(), pal.window());
    const Analysis* a = m_document->analysis();
    const double duration = a && a->fps > 0 ? (a->frames - 1) / a->fps : 0.0;
    const int left = TimePlot::kLeftMargin, right = width() - TimePlot::kRightMargin;
    const int trackTop = 6, trackBottom = height() - 12;

    // The track: the clip's extent in the visible range.
    QRectF track(std::max<double>(left, xOf(0.0)), trackTop,
                 std::min<double>(right, xOf(duration)) - std::max<double>(left, xOf(0.0)),
                 trackBottom - trackTop);
    p.setPen(Qt::NoPen);
    p.setBrush(pal.base());
    p.drawRoundedRect(track, 3, 3);
    QColor dim = pal.color(QPalette::Text);
    dim.setAlphaF(0.35);

    // Second ticks (finer when zoomed in).
    const double span = m_upper - m_lower;
    const double step = span > 40 ? 10 : span > 8 ? 1 : span > 2 ? 0.5 : 0.1;
    p.setPen(QPen(dim, 1));
    QFont small = font();
    small.setPointSizeF(font().pointSizeF() * 0.8);
    p.setFont(small);
    for (double t = std::ceil(m_lower / step) * step; t <= m_upper; t += step) {
        const double x = xOf(t);
        if (x < left || x > right)
            continue;
        const bool major = std::fabs(std::remainder(t, step * 2)) < 1e-6;
        p.drawLine(QPointF(x, trackBottom), QPointF(x, trackBottom + (major ? 4 : 2)));
    }
    if (!a)
        return;
    p.setClipRect(QRect(left - 8, 0, right - left + 16, height()));
    // At the detail the track can show: outside the visible range nothing is drawn, and one
    // tick per pixel column (an hour's 20,000 candidates would otherwise be drawn one by one).
    const int columns = std::max(1, right - left + 17);
    std::vector<bool> ticked(size_t(columns), false);
    p.setPen(QPen(candidateColour(), 1.2));
    for (const Candidate& c : a->candidates) {
        const double x = xOf(a->timeOf(c.frame));
        const int column = int(std::floor(x)) - (left - 8);
        if (column < 0 || column >= columns || ticked[size_t(column)])
            continue;
        ticked[size_t(column)] = true;
        p.drawLine(QPointF(x, trackTop + 3), QPointF(x, trackBottom - 3));
    }
    // Keyposes: filled triangles, so they differ from candidates by shape too; those within
    // 2 px of the previous one drawn are hidden under it anyway (keyposes are in time order).
    p.setPen(QPen(keyposeColour().darker(140), 1));
    p.setBrush(keyposeColour());
    const std::vector<int>& keys = m_document->keyposes();
    auto first = std::lower_bound(keys.begin(), keys.end(),
                                  int(std::floor(timeAt(left - 8) * a->fps)));
    double lastX = -1e9;
    for (auto it = first; it != keys.end(); ++it) {
        const double x = xOf(a->timeOf(*it));
        if (x > right + 8)
            break;
        if (x - lastX < 2.0)
            continue;
        lastX = x;
        QPainterPath tri;
        tri.moveTo(x, trackTop + 2);
        tri.lineTo(x - 6, trackBottom + 2);
        tri.lineTo(x + 6, trackBottom + 2);
        tri.closeSubpath();
        p.drawPath(tri);
    }
    const double cx = xOf(m_cursor);
    p.setPen(QPen(pal.color(QPalette::Highlight), 2));
    p.drawLine(QPointF(cx, 1), QPointF(cx, height() - 1));
}

void Timeline::mousePressEvent(QMouseEvent* event)
{
    if (event->button() == Qt::LeftButton)
        emit seekRequested(timeAt(event->position().x()));
}

void Timeline::mouseMoveEvent(QMouseEvent* event)
{
    if (event->buttons() & Qt::LeftButton)
        emit seekRequested(timeAt(event->position().x()));
}

}  // namespace keypose::ui
