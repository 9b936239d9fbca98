// The overview strip (issue 17): the whole clip across the time panes' margins — its speed as a
// min/max band per pixel column, a tick per keypose column while they are apart — with the time
// window's span marked and the playhead. Shown by the clip view only while the window shows less
// than the whole clip (so a clip at fit all looks as before). Press and drag moves the span (its
// centre follows the pointer; a pan by hand, so follow turns off); the wheel zooms about the
// pointer's time, as in the plots. Draws what it is handed; TimeAxisGroup owns the span.
#pragma once

#include <QWidget>
#include <vector>

namespace keypose::ui {

class KeyposeDocument;

class TimeOverview : public QWidget {
    Q_OBJECT
public:
    static constexpr int kHeight = 26;
    static constexpr double kMinKeyposeSpacing = 3.0; // px, on average, for keypose ticks
    explicit TimeOverview(KeyposeDocument* document, QWidget* parent = nullptr);

    void setSpan(double lower, double upper); // the time window
    void setCursorTime(double seconds);
    double xOf(double seconds) const; // the strip's x of a clip time (tests)
    double timeAt(double x) const;
    QSize sizeHint() const override { return { 600, kHeight }; }
    QSize minimumSizeHint() const override { return { 100, kHeight }; }

signals:
    void centreRequested(double seconds); // press / drag: the span's new centre
    void zoomRequested(double atSeconds, double factor);
    void panRequested(double seconds);

protected:
    void paintEvent(QPaintEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;

private:
    double duration() const;
    void rebuildBand(); // the speed band, per column: the clip's whole length, so once per size

    KeyposeDocument* m_document;
    double m_lower = 0.0, m_upper = 1.0, m_cursor = 0.0;
    double m_grab = 0.0; // where in the span the press landed (seconds from its centre)
    std::vector<float> m_bandLow, m_bandHigh; // per column, 0..1 of the strip's height
    double m_bandTop = 1.0;
};

} // namespace keypose::ui
