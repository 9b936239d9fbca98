#include "ui/views/skeleton_view.h"

#include "ui/views/skeleton_view_impl.h"
#include "ui/views/view_surface.h"

#include "core/kinematics/forward_kinematics.h"
#include "ui/render/camera.h"
#include "ui/render/gl_format.h"
#include "ui/render/skeleton_mesh.h"
#include "ui/render/skeleton_renderer.h"

#include <QCoreApplication>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLFramebufferObject>
#include <QOpenGLWidget>
#include <QOpenGLWindow>
#include <QTimer>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <utility>

namespace keypose::ui {


SkeletonView::SurfaceKind SkeletonView::defaultSurfaceKind()
{
    return qEnvironmentVariable("KEYPOSE_VIEW_SURFACE") == QLatin1String("widget")
        ? SurfaceKind::Widget
        : SurfaceKind::Window;
}

SkeletonView::SkeletonView(QWidget* parent)
    : SkeletonView(defaultSurfaceKind(), parent)
{
}

SkeletonView::SkeletonView(SurfaceKind kind, QWidget* parent)
    : QWidget(parent)
    , m_impl(std::make_unique<Impl>())
{
    setMinimumSize(160, 120);
    setFocusPolicy(Qt::StrongFocus);
    Impl& d = *m_impl;
    d.kind = kind;
    d.progressive = qEnvironmentVariable("KEYPOSE_PROGRESSIVE_AA") != QLatin1String("0");
    d.cacheEnabled = qEnvironmentVariable("KEYPOSE_VIEW_CACHE") != QLatin1String("0");
    d.partialRestore = qEnvironmentVariable("KEYPOSE_VIEW_CACHE") != QLatin1String("full");
    d.stillSamples = viewSampleCount();
    if (!d.progressive && d.stillSamples > 0)
        d.cacheEnabled = false; // every frame is drawn multisampled, straight from the scene
    // With progressive AA only the still frame is multisampled (its own FBO, Impl); without it
    // every frame is, straight into a multisampled surface.
    const int samples = d.progressive ? 0 : d.stillSamples;
    if (kind == SurfaceKind::Widget)
        d.surface = new ViewGlWidget(
            this, samples, d.progressive && d.cacheEnabled && d.partialRestore);
    else
        d.surface = new ViewGlWindow(this, samples);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(d.surface->widget());
    d.restTimer.setSingleShot(true);
    d.restTimer.setInterval(Impl::kRestMs);
    connect(&d.restTimer, &QTimer::timeout, this, [this] {
        if (!m_impl->lastWasStill)
            m_impl->surface->requestPaint(); // not marked changed: the antialiased still frame
    });
}

void SkeletonView::changed()
{
    m_impl->changed = true;
    m_impl->surface->requestPaint();
}

void SkeletonView::requestFrame()
{
    m_impl->surface->requestPaint();
}

SkeletonView::~SkeletonView()
{
    // hellogl2: GL objects go while the surface's context can still be made current. The
    // context outlives this destructor (the surface, a child, owns it), so drop the cleanup
    // slot too.
    Impl& d = *m_impl;
    if (QOpenGLContext* c = d.surface->context())
        disconnect(c, nullptr, this, nullptr);
    if (d.renderer.isInitialized() && d.surface->makeCurrent()) {
        d.releaseTargets();
        d.renderer.release();
        d.surface->doneCurrent();
    }
}

SkeletonView::SurfaceKind SkeletonView::surfaceKind() const
{
    return m_impl->kind;
}

QWindow* SkeletonView::nativeWindow() const
{
    return m_impl->kind == SurfaceKind::Window ? static_cast<ViewGlWindow*>(m_impl->surface)
                                               : nullptr;
}

void SkeletonView::setClip(const Clip* clip)
{
    Impl& d = *m_impl;
    d.clip = clip;
    d.frame = 0;
    d.keyframes.clear();
    d.ghostSet.clear();
    if (clip && clip->skeleton.jointCount() > 0) {
        d.metrics = measureClip(*clip);
        d.builder = SkeletonMeshBuilder(clip->skeleton, d.metrics);
    } else {
        d.clip = nullptr;
        d.metrics = SceneMetrics {};
        d.builder = SkeletonMeshBuilder {};
    }
    d.gridDirty = true;
    d.ghostsDirty = true;
    d.layerValid = false;
    frameSkeleton();
}

void SkeletonView::setFrame(int frame)
{
    Impl& d = *m_impl;
    const int count = d.clip ? d.clip->motion.frameCount() : 0;
    d.frame = count > 0 ? std::clamp(frame, 0, count - 1) : 0;
    changed();
}

void SkeletonView::setKeyposeFrames(const std::vector<int>& frames)
{
    m_impl->keyframes = frames;
    std::sort(m_impl->keyframes.begin(), m_impl->keyframes.end());
    m_impl->ghostSet.clear();
    m_impl->ghostsDirty = true;
    changed();
}

void SkeletonView::setGhostWindow(double seconds)
{
    m_impl->ghostWindow = std::max(0.0, seconds);
    m_impl->ghostsDirty = true;
    changed();
}

void SkeletonView::setMaxGhosts(int count)
{
    if (m_impl->maxGhosts == count)
        return;
    m_impl->maxGhosts = std::max(0, count);
    m_impl->ghostsDirty = true;
    changed();
}

int SkeletonView::maxGhosts() const
{
    return m_impl->maxGhosts;
}

double SkeletonView::ghostWindow() const
{
    return m_impl->ghostWindow;
}

std::vector<int> SkeletonView::ghostFrames() const
{
    return m_impl->ghosts ? m_impl->ghostsFor(m_impl->frame) : std::vector<int> {};
}

void SkeletonView::setGhostsVisible(bool on)
{
    m_impl->ghosts = on;
    changed();
}

void SkeletonView::setFollowRoot(bool on)
{
    m_impl->follow = on;
    changed();
}

bool SkeletonView::ghostsVisible() const
{
    return m_impl->ghosts;
}
bool SkeletonView::followRoot() const
{
    return m_impl->follow;
}
int SkeletonView::frame() const
{
    return m_impl->frame;
}
QMatrix4x4 SkeletonView::viewMatrix() const
{
    return m_impl->camera.viewMatrix();
}
float SkeletonView::fovYDegrees() const
{
    return m_impl->camera.fovYDegrees;
}

void SkeletonView::orbitBy(float yawDegrees, float pitchDegrees)
{
    m_impl->camera.yawDegrees += yawDegrees;
    m_impl->camera.pitchDegrees
        = std::clamp(m_impl->camera.pitchDegrees + pitchDegrees, -89.f, 89.f);
    changed();
}

void SkeletonView::zoomBy(float wheelSteps)
{
    m_impl->camera.zoom(wheelSteps);
    changed();
}

void SkeletonView::frameSkeleton()
{
    Impl& d = *m_impl;
    const float aspect = height() > 0 ? float(width()) / float(height()) : 1.f;
    if (d.metrics.bounds.isEmpty()) {
        d.camera.fit(QVector3D(0.f, 0.5f, 0.f), 1.f, aspect);
    } else {
        const Eigen::Vector3d c = d.metrics.bounds.center();
        // A box fits in less than its bounding sphere; 0.68 of the half diagonal still shows
        // every corner at the default 15° elevation for walk-like extents.
        const float r
            = float(std::max(0.34 * d.metrics.bounds.diagonal().norm(), 0.6 * d.metrics.height));
        d.camera.yawDegrees = 35.f;
        d.camera.pitchDegrees = 15.f;
        d.camera.fit(QVector3D(float(c.x()), float(c.y()), float(c.z())), r, aspect);
    }
    changed();
}

void SkeletonView::initializeScene(QOpenGLContext* context)
{
    Impl& d = *m_impl;
    connect(context, &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        if (!m_impl->surface->makeCurrent())
            return;
        m_impl->releaseTargets();
        m_impl->renderer.release();
        m_impl->surface->doneCurrent();
    });
    if (!d.renderer.initialize())
        qWarning("SkeletonView: %s", qPrintable(d.renderer.error()));
    d.gridDirty = true;
    // A new context (first show, reparenting): nothing cached survives it.
    d.layerValid = false;
    d.holdsLayer = false;
    d.changed = true;
}

void SkeletonView::resizeScene()
{
    // Qt sets the viewport to the framebuffer size itself. A resize is a change (drag of the
    // splitter): fast frames until it stops.
    m_impl->changed = true;
    m_impl->layerValid = false;
    m_impl->holdsLayer = false;
}

QImage SkeletonView::grabFramebuffer()
{
    Impl& d = *m_impl;
    QImage image = d.offscreen(this,
        [&](QOpenGLExtraFunctions* gl, GLuint target, QSize size, const RenderTheme& theme) {
            if (d.renderer.isInitialized())
                d.drawStill(gl, target, size, d.prepare(theme, size));
            else
                Impl::clearTarget(gl, theme);
        });
    image.setDevicePixelRatio(devicePixelRatioF());
    return image;
}

SkeletonView::PathCounts SkeletonView::PathProbe::counts() const
{
    return m_view->m_impl->counts;
}

void SkeletonView::PathProbe::setCapture(bool on)
{
    m_view->m_impl->capture = on;
    if (!on)
        m_view->m_impl->captured = QImage();
}

QImage SkeletonView::PathProbe::captured() const
{
    return m_view->m_impl->captured;
}

bool SkeletonView::PathProbe::capturedWasStill() const
{
    return m_view->m_impl->capturedStill;
}

bool SkeletonView::PathProbe::lastWasStill() const
{
    return m_view->m_impl->lastWasStill;
}

QImage SkeletonView::PathProbe::renderUncached()
{
    Impl& d = *m_view->m_impl;
    if (!d.renderer.isInitialized())
        return {};
    return d.offscreen(m_view,
        [&](QOpenGLExtraFunctions* gl, GLuint, QSize size, const RenderTheme& theme) {
            Impl::clearTarget(gl, theme);
            DrawParams params = d.prepare(theme, size);
            params.cullGhostBackFaces = d.progressive;
            const InstanceBatch* ghosts = d.ghosts ? &d.ghostBatch : nullptr;
            // The order of a cached frame: grid and ghosts, then the shadow and the live pose.
            params.parts = kDrawGrid | kDrawGhosts;
            d.renderer.draw(params, d.live, ghosts);
            gl->glClear(GL_DEPTH_BUFFER_BIT); // as the cached frame, which copies colour only
            params.parts = kDrawShadows | kDrawLive;
            d.renderer.draw(params, d.live, ghosts);
        })
        .convertToFormat(QImage::Format_RGBA8888);
}

void SkeletonView::paintScene(unsigned target, QSize size, bool preserved)
{
    Impl& d = *m_impl;
    const RenderTheme theme = Impl::themeFor(palette());
    QOpenGLExtraFunctions* gl = d.surface->context()->extraFunctions();
    const auto clear = [&] { Impl::clearTarget(gl, theme); };
    if (!d.renderer.isInitialized()) {
        clear();
        emit frameDrawn();
        return;
    }
    DrawParams params = d.prepare(theme, size);
    const InstanceBatch* ghosts = d.ghosts ? &d.ghostBatch : nullptr;

    const bool still = d.progressive && !d.changed;
    d.changed = false;
    d.lastWasStill = still;
    const bool held = preserved && d.holdsLayer && d.heldTarget == target;
    d.holdsLayer = false; // until a cached frame below says otherwise
    if (still) {
        d.drawStill(gl, target, size, params);
        ++d.counts.still;
        d.captureTarget(gl, target, size, true);
        emit frameDrawn();
        return;
    }
    if (d.progressive)
        d.restTimer.start();
    params.cullGhostBackFaces = d.progressive; // a fast frame: the still one comes at rest

    Impl::LayerKey key;
    key.view = params.view;
    key.projection = params.projection;
    key.size = size;
    key.background = theme.background.rgb();
    key.ghostGeneration = d.ghostBatch.generation;
    key.ghosts = d.ghosts;
    key.gridCenter = params.gridCenter;
    // Build the layer only when the background held still for two frames in a row: while the
    // camera is dragged or follows the root it changes every frame, and drawing it directly is
    // cheaper than drawing it into the layer and copying it.
    const bool reuse = d.cacheEnabled && d.layerValid && d.layerKey == key;
    const bool build = d.cacheEnabled && !reuse && d.previousKey == key;
    d.previousKey = key;
    if (!reuse && !build) {
        clear();
        d.renderer.draw(params, d.live, ghosts);
        ++d.counts.direct;
        d.captureTarget(gl, target, size, false);
        emit frameDrawn();
        return;
    }
    if (build) {
        if (!d.layer || d.layer->size() != size) {
            d.layer = std::make_unique<QOpenGLFramebufferObject>(
                size, QOpenGLFramebufferObject::CombinedDepthStencil);
        }
        d.layer->bind();
        gl->glViewport(0, 0, size.width(), size.height());
        clear();
        DrawParams back = params;
        back.parts = kDrawGrid | kDrawGhosts;
        d.renderer.draw(back, d.live, ghosts);
        gl->glBindFramebuffer(GL_FRAMEBUFFER, target);
        d.layerKey = key;
        d.layerValid = true;
    }
    // Colour only: the live pose is drawn over the ghosts and its shadow over the floor. (At
    // rest the ghosts are drawn last again, over the live pose, as before.) Only the previous
    // pose's rectangle when the framebuffer still holds layer + previous pose.
    const bool partial = reuse && held && d.partialRestore;
    const QRect restore = partial ? d.liveRect : QRect(QPoint(0, 0), size);
    if (!restore.isEmpty()) {
        const int x0 = restore.left(), y0 = restore.top();
        const int x1 = restore.right() + 1, y1 = restore.bottom() + 1;
        gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, d.layer->handle());
        gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
        gl->glBlitFramebuffer(x0, y0, x1, y1, x0, y0, x1, y1, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        gl->glBindFramebuffer(GL_FRAMEBUFFER, target);
        gl->glScissor(x0, y0, x1 - x0, y1 - y0);
        gl->glEnable(GL_SCISSOR_TEST);
        gl->glClear(GL_DEPTH_BUFFER_BIT);
        gl->glDisable(GL_SCISSOR_TEST);
    }
    params.parts = kDrawShadows | kDrawLive;
    d.renderer.draw(params, d.live, ghosts);
    d.liveRect = d.liveBounds(params.projection * params.view, params.groundY, size);
    d.holdsLayer = true;
    d.heldTarget = target;
    ++(build ? d.counts.layerBuilt : d.counts.layerReused);
    d.counts.partialRestores += partial;
    d.captureTarget(gl, target, size, false);
    emit frameDrawn();
}

void SkeletonView::mousePressEvent(QMouseEvent* event)
{
    m_impl->lastMouse = event->position().toPoint();
    event->accept();
}

void SkeletonView::mouseMoveEvent(QMouseEvent* event)
{
    Impl& d = *m_impl;
    const QPoint p = event->position().toPoint();
    const QPoint delta = p - d.lastMouse;
    d.lastMouse = p;
    const bool pan = (event->buttons() & Qt::MiddleButton)
        || ((event->buttons() & Qt::LeftButton) && (event->modifiers() & Qt::ShiftModifier));
    if (pan)
        d.camera.pan(float(delta.x()), float(delta.y()), float(height()));
    else if (event->buttons() & Qt::LeftButton)
        d.camera.orbit(float(delta.x()), float(delta.y()));
    else
        return;
    changed();
}

void SkeletonView::wheelEvent(QWheelEvent* event)
{
    // 120 units per notch; touchpads send smaller steps.
    m_impl->camera.zoom(float(event->angleDelta().y()) / 120.f);
    changed();
    event->accept();
}

void SkeletonView::mouseDoubleClickEvent(QMouseEvent* event)
{
    frameSkeleton();
    event->accept();
}

} // namespace keypose::ui
