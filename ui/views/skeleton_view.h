// The 3-D view: draws the skeleton of one pose it is handed, the ground grid with a shadow,
// and faint keypose ghosts. Owns its GL objects; makes no decision about the clip.
#pragma once

#include "core/model/clip.h"

#include <QMatrix4x4>
#include <QOpenGLWidget>
#include <memory>
#include <vector>

namespace keypose::ui {

class SkeletonView : public QOpenGLWidget {
    Q_OBJECT
public:
    explicit SkeletonView(QWidget* parent = nullptr);
    ~SkeletonView() override;

    // The clip is borrowed: it must outlive the view or be replaced with setClip(nullptr).
    void setClip(const Clip* clip);
    void setFrame(int frame);
    void setKeyposeFrames(const std::vector<int>& frames);  // ghosts are drawn at these
    void setGhostsVisible(bool on);
    void setFollowRoot(bool on);
    bool ghostsVisible() const;
    bool followRoot() const;
    int frame() const;

    // The camera, for "same camera as the view" exports (ThumbnailOptions::viewMatrix/fovY).
    QMatrix4x4 viewMatrix() const;
    float fovYDegrees() const;
    // Orbit/zoom by program (tests, keyboard shortcuts): degrees and wheel steps.
    void orbitBy(float yawDegrees, float pitchDegrees);
    void zoomBy(float wheelSteps);

public slots:
    void frameSkeleton();  // fit the camera to the whole motion's extent

signals:
    void frameDrawn();  // emitted after each paintGL, for benchmarks and tests

protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;  // frame the whole motion

private:
    void changed(); // the picture changed: fast frame now, antialiased one when it rests
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace keypose::ui
