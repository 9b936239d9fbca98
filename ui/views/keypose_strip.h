// The paper's "train of still images": keyposes as small rendered thumbnails in time order.
#pragma once

#include "core/model/clip.h"

#include <QWidget>
#include <memory>
#include <vector>

namespace keypose::ui {

class KeyposeStrip : public QWidget {
    Q_OBJECT
public:
    explicit KeyposeStrip(QWidget* parent = nullptr);
    ~KeyposeStrip() override;

    void setClip(const Clip* clip);                   // borrowed
    void setKeyposes(const std::vector<int>& frames); // re-renders only frames not cached
    void setCurrentFrame(int frame);                  // highlights the nearest keypose at/before
    QSize sizeHint() const override;
    // False when offscreen GL is unavailable and placeholders are drawn instead.
    bool thumbnailsAvailable() const;

signals:
    void frameClicked(int frame);

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;  // scrolls horizontally when thumbnails overflow

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace keypose::ui
