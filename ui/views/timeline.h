// The timeline scrubber: the shared visible time range with second ticks, candidate ticks,
// keypose triangles and the cursor. Click or drag seeks. Aligned with the plots' margins.
// Below the track two rows (issue 8): another method's keyposes (the method switch) and the
// ground truth; dragging a ground-truth mark asks to move it (one undoable command, on release).
#pragma once

#include <QWidget>
#include <vector>

namespace keypose::ui {

class KeyposeDocument;

class Timeline : public QWidget {
    Q_OBJECT
public:
    explicit Timeline(KeyposeDocument* document, QWidget* parent = nullptr);

    void setRange(double lower, double upper);  // visible seconds (the plots' x range)
    void setCursorTime(double seconds);
    // The compared method's keyposes (file frames, ascending); empty: its row is blank.
    void setMethodFrames(const std::vector<int>& frames);
    // The ground-truth row's vertical extent (for tests that drag a mark).
    int truthRowY() const;
    double xOfFrame(int frame) const;
    QSize sizeHint() const override { return {600, 34 + kRowsHeight}; }
    QSize minimumSizeHint() const override { return {100, 30 + kRowsHeight}; }

    static constexpr int kRowsHeight = 24; // the method row and the truth row
    // Candidate ticks are drawn only while those in view are at least this far apart on average.
    static constexpr double kMinCandidateSpacing = 3.0; // px
    bool candidatesShown() const { return m_candidatesShown; } // at the last paint
    // Keyposes are triangles while at least this far apart on average, else one line per column.
    static constexpr double kMinTriangleSpacing = 6.0; // px
    bool keyposeTriangles() const { return m_keyposeTriangles; } // at the last paint

signals:
    void seekRequested(double seconds);
    // A ground-truth mark dragged from one frame to another (released on a free frame).
    void truthMoveRequested(int from, int to);
    // The wheel, as in the plots (zoom about the pointer; Shift: pan).
    void zoomRequested(double atSeconds, double factor);
    void panRequested(double seconds);

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;

private:
    double xOf(double seconds) const;
    double timeAt(double x) const;
    int frameAt(double x) const; // nearest file frame, clamped to the clip
    void paintRows(QPainter& p, int left, int right);

    KeyposeDocument* m_document;
    double m_lower = 0.0, m_upper = 1.0, m_cursor = 0.0;
    std::vector<int> m_methodFrames;
    int m_dragFrom = -1; // the truth mark being dragged, -1: none
    int m_dragTo = -1;
    bool m_candidatesShown = true;
    bool m_keyposeTriangles = true;
};

}  // namespace keypose::ui
