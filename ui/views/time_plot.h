// A QCustomPlot whose x axis is clip time in seconds, with the shared cursor; TimeAxisGroup keeps
// several of them (and the timeline) on one visible range. Every time plot uses the same fixed
// left/right margins, so a given time is at the same x pixel in every pane.
#pragma once

#include "ui/views/time_window.h"

#include <qcustomplot.h>

#include <QObject>
#include <vector>

namespace keypose::ui {

class TimePlot : public QCustomPlot {
    Q_OBJECT
public:
    static constexpr int kLeftMargin = 64;
    static constexpr int kRightMargin = 18;

    explicit TimePlot(QWidget* parent = nullptr);

    void setCursorTime(double seconds);
    double cursorTime() const { return m_cursorTime; }
    // Interaction: left click/drag seeks, wheel zooms time about the pointer, Shift+wheel (or
    // a horizontal wheel) and right or middle drag pan, double click fits the whole clip. The
    // plot asks; TimeAxisGroup moves the one time window.

signals:
    void seekRequested(double seconds);
    void fitAllRequested();
    void zoomRequested(double atSeconds, double factor); // factor > 1 zooms in
    void panRequested(double seconds);

protected:
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void changeEvent(QEvent* event) override;
    // Colours from the widget palette, so the plots follow a dark or light desktop theme.
    virtual void applyPalette();

    QCPLayer* m_cursorLayer = nullptr;  // buffered separately: moving the cursor redraws only it

private:
    QCPItemStraightLine* m_cursor = nullptr;
    double m_cursorTime = 0.0;
    bool m_seeking = false;
    bool m_panning = false;
    int m_panLastX = 0;
};

// A wheel event as the time panes read it (plots, timeline, overview): `zoom` > 1 zooms in by
// one notch per 120 eighths of a degree; with Shift or a horizontal wheel, `pan` is the share
// of the visible span to move by (10 % per notch, positive = later).
struct TimeWheel {
    double zoom = 1.0;
    double pan = 0.0;
};
TimeWheel readTimeWheel(const QWheelEvent* event);

// The one time window of the clip view (issue 17): holds the TimeWindow and sets its range on
// every plot; the timeline and the overview listen to rangeChanged. Every change of the visible
// span goes through here (a plot's own xAxis->setRange is clamped and shared too).
class TimeAxisGroup : public QObject {
    Q_OBJECT
public:
    explicit TimeAxisGroup(QObject* parent = nullptr);
    void addPlot(TimePlot* plot);
    // A new clip: its length (last frame time) and frame rate; fits all and follows.
    void setClip(double seconds, double fps);
    void setDuration(double seconds) { setClip(seconds, m_window.fps); }
    QCPRange range() const { return QCPRange(m_window.lower, m_window.upper); }
    const TimeWindow& window() const { return m_window; }
    bool follows() const { return m_window.follow; }

public slots:
    void setRange(const QCPRange& range);
    void fitAll();
    void zoom(double factor);  // > 1 zooms in, about the playhead when in view, else the centre
    void zoomAbout(double seconds, double factor);
    void panBy(double seconds); // a pan by hand: follow turns off
    void centreOn(double seconds); // the overview's click: a pan by hand too
    void setFollow(bool on);
    void setPlayhead(double seconds) { m_playhead = seconds; }
    // The playhead moved: pages when following and `playing`, reveals it when it jumped out
    // of view while not playing.
    void showPlayhead(double seconds, bool playing);

signals:
    void rangeChanged(const QCPRange& range);
    void followChanged(bool on);

private:
    void apply();

    std::vector<TimePlot*> m_plots;
    TimeWindow m_window;
    double m_playhead = 0.0;
    bool m_updating = false;
};

// Colours shared by every pane (Okabe–Ito, distinguishable with colour-blindness); keyposes are
// also told apart by shape (filled diamonds vs hollow circles).
inline QColor keyposeColour() { return QColor(0xD5, 0x5E, 0x00); }   // vermillion
inline QColor candidateColour() { return QColor(0x80, 0x80, 0x80); } // grey
inline QColor selectedColour() { return QColor(0x00, 0x72, 0xB2); }  // blue
inline QColor truthColour() { return QColor(0x00, 0x9E, 0x73); }     // bluish green
inline QColor methodColour() { return QColor(0xCC, 0x79, 0xA7); }    // reddish purple

// Replots `plot` once on the next event-loop pass and then only schedules its repaint
// (update(), not repaint()): with a GL view in the window every synchronous repaint composites
// the whole window, so edits that touch several panes must share one composition.
void queueReplot(QCustomPlot* plot);

// A uniformly sampled curve (v[n] at time (first + n) / fps, as Analysis::timeOf) at the detail `columns` pixel columns across
// `range` can show: the samples themselves when there are at most two per column, else each
// column's minimum and maximum (in time order, at their own times), so no peak or dip is lost.
// Columns are equal slices of `range`; samples outside it are left out but one either side.
void decimateMinMax(const double* v, int n, int first, double fps, const QCPRange& range,
                    int columns, QVector<double>& t, QVector<double>& y);

// A ticker whose step keeps neighbouring tick labels of `axis` apart: at least one label
// height plus a small gap (kLabelGap) at the axis' current length, else QCustomPlot's own
// step. Issue 15: at the default size the speed axis' and the colour scale's numbers
// overlapped (a fixed tick count does not know how short a pane is). The axis' length is the
// last layout's (QCustomPlot makes ticks before it lays out), so installSpacedTicker also
// replots once more when a layout changed it.
class SpacedTicker : public QCPAxisTicker {
public:
    static constexpr int kLabelGap = 4;
    explicit SpacedTicker(QCPAxis* axis)
        : m_axis(axis)
    {
    }
    int lengthUsed() const { return m_length; } // pixels the last ticks were made for
    static int axisLength(const QCPAxis* axis);

protected:
    double getTickStep(const QCPRange& range) override;

private:
    QCPAxis* m_axis;
    int m_length = -1;
};
void installSpacedTicker(QCustomPlot* plot, QCPAxis* axis);

// The viridis colour map (perceptually uniform, readable with colour-blindness).
QCPColorGradient viridisGradient();

}  // namespace keypose::ui
