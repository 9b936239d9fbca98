#include "ui/views/timeline.h"

#include "ui/models/keypose_document.h"
#include "ui/views/time_plot.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>
#include <algorithm>
#include <utility>
#include <cmath>
#include <vector>

namespace keypose::ui {

Timeline::Timeline(KeyposeDocument* document, QWidget* parent)
    : QWidget(parent), m_document(document)
{
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    setMinimumHeight(30 + kRowsHeight);
    setMaximumHeight(40 + kRowsHeight);
    setCursor(Qt::PointingHandCursor);
    setToolTip(tr("Timeline: click or drag to seek; ▲ keyposes, | candidates; below: ▼ the "
                  "compared method's keyposes, ◆ ground truth (T marks, drag to move)"));
    auto repaint = [this] { update(); };
    connect(document, &KeyposeDocument::analysisChanged, this, repaint);
    connect(document, &KeyposeDocument::editsChanged, this, repaint);
    connect(document, &KeyposeDocument::truthChanged, this, repaint);
    connect(document, &KeyposeDocument::clipChanged, this, [this] { m_dragFrom = -1; });
}

void Timeline::setMethodFrames(const std::vector<int>& frames)
{
    m_methodFrames = frames;
    update();
}

int Timeline::truthRowY() const
{
    return height() - 7;
}

double Timeline::xOfFrame(int frame) const
{
    const Analysis* a = m_document->analysis();
    return a ? xOf(a->timeOf(frame)) : 0.0;
}

int Timeline::frameAt(double x) const
{
    const Analysis* a = m_document->analysis();
    if (!a)
        return 0;
    return std::clamp(int(std::lround(timeAt(x) * a->fps)), 0, std::max(0, a->frames - 1));
}

void Timeline::paintRows(QPainter& p, int left, int right)
{
    const Analysis* a = m_document->analysis();
    const QColor text = palette().color(QPalette::Text);
    // The compared method: small downward triangles (a shape of its own) in reddish purple.
    const int methodY = height() - kRowsHeight - 2;
    p.setPen(QPen(methodColour().darker(140), 1));
    p.setBrush(methodColour());
    double lastX = -1e9;
    for (int frame : m_methodFrames) {
        const double x = xOf(a->timeOf(frame));
        if (x < left - 8 || x - lastX < 2.0)
            continue;
        if (x > right + 8)
            break;
        lastX = x;
        QPainterPath tri;
        tri.moveTo(x - 4.5, methodY + 1);
        tri.lineTo(x + 4.5, methodY + 1);
        tri.lineTo(x, methodY + 9);
        tri.closeSubpath();
        p.drawPath(tri);
    }
    // Ground truth: diamonds in bluish green on a faint line; the dragged one where it would go.
    const int truthY = truthRowY();
    QColor line = text;
    line.setAlphaF(0.15);
    p.setPen(QPen(line, 1));
    p.drawLine(QPointF(left, truthY), QPointF(right, truthY));
    if (!m_document->truth())
        return;
    p.setPen(QPen(truthColour().darker(150), 1));
    p.setBrush(truthColour());
    for (int frame : m_document->truth()->frames) {
        const int shown = frame == m_dragFrom ? m_dragTo : frame;
        const double x = xOf(a->timeOf(shown));
        if (x < left - 8 || x > right + 8)
            continue;
        QPainterPath d;
        d.moveTo(x, truthY - 6);
        d.lineTo(x + 5, truthY);
        d.lineTo(x, truthY + 6);
        d.lineTo(x - 5, truthY);
        d.closeSubpath();
        p.drawPath(d);
    }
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
    const int trackTop = 6, trackBottom = height() - 12 - kRowsHeight;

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
    // Candidate ticks only while they are readable (issue 17): at under kMinCandidateSpacing px
    // apart on average the ticks would fill the track solid; keyposes are always drawn.
    const auto before = std::partition_point(a->candidates.begin(), a->candidates.end(),
        [&](const Candidate& c) { return a->timeOf(c.frame) < m_lower; });
    const auto after = std::partition_point(before, a->candidates.end(),
        [&](const Candidate& c) { return a->timeOf(c.frame) <= m_upper; });
    m_candidatesShown = after - before == 0
        || double(right - left) / double(after - before) >= kMinCandidateSpacing;
    for (auto it = m_candidatesShown ? before : after; it != after; ++it) {
        const Candidate& c = *it;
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
    // Denser than kMinTriangleSpacing px on average (an hour at fit all), the triangles would
    // merge into a bar: each keypose column gets a thin line of the keypose colour instead.
    const auto last
        = std::upper_bound(first, keys.end(), int(std::ceil(timeAt(right + 8) * a->fps)));
    m_keyposeTriangles = last - first == 0
        || double(right - left) / double(last - first) >= kMinTriangleSpacing;
    double lastX = -1e9;
    for (auto it = first; it != keys.end(); ++it) {
        const double x = xOf(a->timeOf(*it));
        if (x > right + 8)
            break;
        if (!m_keyposeTriangles) {
            if (std::floor(x) != std::floor(lastX))
                p.fillRect(QRectF(std::floor(x), trackTop + 1, 1.0, trackBottom - trackTop),
                           keyposeColour());
            lastX = x;
            continue;
        }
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
    paintRows(p, left, right);
    const double cx = xOf(m_cursor);
    p.setPen(QPen(pal.color(QPalette::Highlight), 2));
    p.drawLine(QPointF(cx, 1), QPointF(cx, height() - 1));
}

void Timeline::mousePressEvent(QMouseEvent* event)
{
    if (event->button() != Qt::LeftButton)
        return;
    const QPointF at = event->position();
    m_dragFrom = -1;
    // A press on a ground-truth mark (its row, within 6 px) starts dragging the nearest one.
    if (const auto& truth = m_document->truth();
        truth && m_document->analysis() && std::abs(at.y() - truthRowY()) <= 8) {
        double best = 6.5;
        for (int frame : truth->frames)
            if (const double d = std::abs(xOfFrame(frame) - at.x()); d < best) {
                best = d;
                m_dragFrom = m_dragTo = frame;
            }
    }
    emit seekRequested(m_dragFrom >= 0 ? m_document->analysis()->timeOf(m_dragFrom)
                                       : timeAt(at.x()));
}

void Timeline::mouseMoveEvent(QMouseEvent* event)
{
    if (!(event->buttons() & Qt::LeftButton))
        return;
    if (m_dragFrom >= 0) {
        m_dragTo = frameAt(event->position().x());
        update();
        emit seekRequested(m_document->analysis()->timeOf(m_dragTo));
        return;
    }
    emit seekRequested(timeAt(event->position().x()));
}

void Timeline::mouseReleaseEvent(QMouseEvent* event)
{
    if (event->button() != Qt::LeftButton || m_dragFrom < 0)
        return;
    const int from = std::exchange(m_dragFrom, -1);
    const int to = frameAt(event->position().x());
    update();
    // Onto another mark: nothing moves (two marks never merge by accident).
    if (to != from && !m_document->isTruthFrame(to))
        emit truthMoveRequested(from, to);
}

void Timeline::wheelEvent(QWheelEvent* event)
{
    const TimeWheel wheel = readTimeWheel(event);
    if (wheel.pan != 0.0)
        emit panRequested(wheel.pan * (m_upper - m_lower));
    else if (wheel.zoom != 1.0)
        emit zoomRequested(timeAt(event->position().x()), wheel.zoom);
    event->accept();
}

}  // namespace keypose::ui
