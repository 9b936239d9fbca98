// The 3-D view: draws the skeleton of one pose it is handed, the ground grid with a shadow,
// and faint keypose ghosts. Owns its GL objects; makes no decision about the clip.
//
// It draws into one of two GL surfaces (docs/rendering.md, "Surface"): a QOpenGLWindow in a
// window container (the default: a native child window that presents itself, so a playback
// frame costs the view's pixels only), or a QOpenGLWidget, which Qt composes into the whole
// window on every frame (KEYPOSE_VIEW_SURFACE=widget; for platforms where native child windows
// misbehave). Both draw the same picture with the same code.
#pragma once

#include "core/model/clip.h"

#include <QImage>
#include <QMatrix4x4>
#include <QWidget>
#include <memory>
#include <vector>

class QOpenGLContext;
class QWindow;

namespace keypose::ui {

template <class Base>
class GlSurfaceOf;

class SkeletonView : public QWidget {
    Q_OBJECT
public:
    enum class SurfaceKind { Window, Widget };
    // KEYPOSE_VIEW_SURFACE=widget or =window, else Window.
    static SurfaceKind defaultSurfaceKind();

    explicit SkeletonView(QWidget* parent = nullptr);
    explicit SkeletonView(SurfaceKind kind, QWidget* parent = nullptr);
    ~SkeletonView() override;

    // The clip is borrowed: it must outlive the view or be replaced with setClip(nullptr).
    void setClip(const Clip* clip);
    void setFrame(int frame);
    void setKeyposeFrames(const std::vector<int>& frames);  // ghosts are drawn at these
    // Ghosts are the keyposes within ±seconds of the current time (docs/rendering.md, "Ghost
    // window"): the window's centre moves in kGhostStepSeconds steps, and at most kMaxGhosts
    // nearest that centre are drawn. 0 = every keypose (the old behaviour).
    static constexpr double kGhostWindowSeconds = 10.0;
    static constexpr double kGhostStepSeconds = 2.0;
    static constexpr int kMaxGhosts = 48;
    void setGhostWindow(double seconds);
    double ghostWindow() const;
    // At most this many ghosts (default kMaxGhosts), those nearest the window's centre.
    void setMaxGhosts(int count);
    int maxGhosts() const;
    // The frames drawn as ghosts for the current frame (sorted; empty with ghosts hidden).
    std::vector<int> ghostFrames() const;
    void setGhostsVisible(bool on);
    void setFollowRoot(bool on);
    bool ghostsVisible() const;
    bool followRoot() const;
    int frame() const;
    SurfaceKind surfaceKind() const;
    QWindow* nativeWindow() const; // the QOpenGLWindow of a Window surface, else nullptr

    // The current picture as the view shows it at rest (antialiased), drawn offscreen at the
    // view's size in device pixels. Null before the view has a GL context (never shown).
    QImage grabFramebuffer();

    // Checking the cached playback path (tests/gl): with capture on, each frame drawn on the
    // surface is read back right after it was drawn (what the cache composed, before the
    // swap); renderUncached() draws the current frame from scratch, in the same order (grid and
    // ghosts, then shadow and live pose) without the layer, offscreen. counts() says which
    // path the frames took. One object so that the view's own interface stays the view's.
    struct PathCounts {
        int direct = 0;        // fast frame drawn from scratch
        int layerBuilt = 0;    // fast frame that (re)built the grid/ghost layer
        int layerReused = 0;   // fast frame over the cached layer (whole copy or partial)
        int partialRestores = 0; // of those, restored only the previous pose's rectangle
        int still = 0;         // antialiased frames at rest
    };
    class PathProbe {
    public:
        PathCounts counts() const;
        void setCapture(bool on);
        QImage captured() const; // the last frame drawn on the surface (null without capture)
        bool capturedWasStill() const;
        // Whether the last frame drawn on the surface was the antialiased picture at rest
        // (what grabFramebuffer() draws), for tests comparing the screen with a snapshot.
        bool lastWasStill() const;
        QImage renderUncached();

    private:
        friend class SkeletonView;
        explicit PathProbe(SkeletonView* view) : m_view(view) {}
        SkeletonView* m_view;
    };
    PathProbe probe() { return PathProbe(this); }

    // The camera, for "same camera as the view" exports (ThumbnailOptions::viewMatrix/fovY).
    QMatrix4x4 viewMatrix() const;
    float fovYDegrees() const;
    // Orbit/zoom by program (tests, keyboard shortcuts): degrees and wheel steps.
    void orbitBy(float yawDegrees, float pitchDegrees);
    void zoomBy(float wheelSteps);

public slots:
    void frameSkeleton();  // fit the camera to the whole motion's extent
    void requestFrame();   // draw the GL surface again (QWidget::update() repaints only the frame)

signals:
    void frameDrawn();  // emitted after each frame drawn on screen, for benchmarks and tests

protected:
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;  // frame the whole motion

private:
    template <class Base>
    friend class GlSurfaceOf; // the GL surfaces (skeleton_view.cpp) call the three below
    // Called by the surface with its context current.
    void initializeScene(QOpenGLContext* context);
    void resizeScene();
    // `preserved`: the target still holds what the previous call drew into it.
    void paintScene(unsigned target, QSize pixels, bool preserved);
    void changed(); // the picture changed: fast frame now, antialiased one when it rests
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace keypose::ui
