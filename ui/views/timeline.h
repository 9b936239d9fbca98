// The timeline scrubber: the shared visible time range with second ticks, candidate ticks,
// keypose triangles and the cursor. Click or drag seeks. Aligned with the plots' margins.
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
    QSize sizeHint() const override { return {600, 34}; }
    QSize minimumSizeHint() const override { return {100, 30}; }

signals:
    void seekRequested(double seconds);

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;

private:
    double xOf(double seconds) const;
    double timeAt(double x) const;

    KeyposeDocument* m_document;
    double m_lower = 0.0, m_upper = 1.0, m_cursor = 0.0;
};

}  // namespace keypose::ui
