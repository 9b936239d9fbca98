// The two GL surfaces SkeletonView draws into (docs/rendering.md, "Surface"): a QOpenGLWidget
// or a QOpenGLWindow in a window container. Private to skeleton_view.cpp.
#pragma once

#include "ui/views/skeleton_view.h"

#include <QCoreApplication>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLWidget>
#include <QOpenGLWindow>
#include <QWheelEvent>
#include <utility>

namespace keypose::ui {

// The GL surface the view draws into; both kinds hand their framebuffer to paintScene().
class GlSurface {
public:
    virtual ~GlSurface() = default;
    virtual QWidget* widget() = 0; // what goes into the view's layout
    virtual void requestPaint() = 0;
    virtual bool makeCurrent() = 0; // false: no context yet
    virtual void doneCurrent() = 0;
    virtual QOpenGLContext* context() const = 0;
};

// What QOpenGLWidget and QOpenGLWindow (Base) do alike: their GL callbacks go to the view.
template <class Base>
class GlSurfaceOf : public Base, public GlSurface {
public:
    template <class... Args>
    explicit GlSurfaceOf(SkeletonView* view, Args&&... args)
        : Base(std::forward<Args>(args)...)
        , m_view(view)
    {
    }
    void requestPaint() override { Base::update(); }
    bool makeCurrent() override
    {
        if (!Base::context())
            return false;
        Base::makeCurrent();
        return true;
    }
    void doneCurrent() override { Base::doneCurrent(); }
    QOpenGLContext* context() const override { return Base::context(); }

protected:
    // Whether the framebuffer still holds the previous frame when paintGL() starts.
    virtual bool preservesContents() const = 0;
    void initializeGL() override { m_view->initializeScene(Base::context()); }
    void resizeGL(int, int) override { m_view->resizeScene(); }
    void paintGL() override
    {
        const qreal dpr = Base::devicePixelRatio();
        m_view->paintScene(Base::defaultFramebufferObject(),
            QSize(qRound(Base::width() * dpr), qRound(Base::height() * dpr)),
            preservesContents());
    }
    SkeletonView* m_view;
};

// A QOpenGLWidget: Qt draws it into a texture and composes the whole top-level window with it
// on every frame. Its framebuffer keeps the last picture (PartialUpdate), so a playback frame
// restores only the previous pose's rectangle. Mouse events it ignores reach the view.
class ViewGlWidget final : public GlSurfaceOf<QOpenGLWidget> {
public:
    ViewGlWidget(SkeletonView* view, int samples, bool partialUpdate)
        : GlSurfaceOf(view, view)
    {
        QSurfaceFormat f = format();
        f.setSamples(samples);
        setFormat(f);
        if (partialUpdate)
            setUpdateBehavior(QOpenGLWidget::PartialUpdate);
        setFocusPolicy(Qt::NoFocus);
    }
    QWidget* widget() override { return this; }

protected:
    bool preservesContents() const override
    {
        return updateBehavior() == QOpenGLWidget::PartialUpdate;
    }
};

// A QOpenGLWindow in QWidget::createWindowContainer: a native child window that swaps its own
// buffers, so the rest of the main window is not composed again for each frame (on llvmpipe at
// 1600x1000 that composition alone costs ~10 ms, docs/rendering.md). After a swap its back
// buffer is undefined (NoPartialUpdate): each playback frame copies the whole cached layer.
// Input goes to the window; it is handed on to the view, which keeps the keyboard focus.
class ViewGlWindow final : public GlSurfaceOf<QOpenGLWindow> {
public:
    ViewGlWindow(SkeletonView* view, int samples)
        : GlSurfaceOf(view, QOpenGLWindow::NoPartialUpdate)
    {
        QSurfaceFormat f = QSurfaceFormat::defaultFormat();
        f.setSamples(samples);
        setFormat(f);
        setFlag(Qt::WindowDoesNotAcceptFocus);
        m_container = QWidget::createWindowContainer(this, view);
        m_container->setFocusPolicy(Qt::NoFocus);
        m_container->setMinimumSize(1, 1);
    }
    QWidget* widget() override { return m_container; }

protected:
    bool preservesContents() const override { return false; }
    void mousePressEvent(QMouseEvent* e) override
    {
        m_view->setFocus(Qt::MouseFocusReason);
        forward(e);
    }
    void mouseReleaseEvent(QMouseEvent* e) override { forward(e); }
    void mouseMoveEvent(QMouseEvent* e) override { forward(e); }
    void mouseDoubleClickEvent(QMouseEvent* e) override { forward(e); }
    void wheelEvent(QWheelEvent* e) override { forward(e); }
    void keyPressEvent(QKeyEvent* e) override { forward(e); }
    void keyReleaseEvent(QKeyEvent* e) override { forward(e); }

private:
    // The container fills the view, so window and view coordinates are the same.
    void forward(QEvent* e) { QCoreApplication::sendEvent(m_view, e); }
    QWidget* m_container = nullptr;
};

}  // namespace keypose::ui
