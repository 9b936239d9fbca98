#include "ui/views/skeleton_view.h"

#include "core/kinematics/forward_kinematics.h"
#include "ui/render/camera.h"
#include "ui/render/skeleton_mesh.h"
#include "ui/render/skeleton_renderer.h"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QWheelEvent>
#include <algorithm>

namespace keypose::ui {

struct SkeletonView::Impl {
    const Clip* clip = nullptr;
    int frame = 0;
    std::vector<int> keyframes;
    bool ghosts = true;
    bool follow = false;

    SceneMetrics metrics;
    SkeletonMeshBuilder builder;
    SkeletonRenderer renderer;
    OrbitCamera camera;
    Pose pose;
    InstanceBatch live;
    InstanceBatch ghostBatch;
    bool gridDirty = true;
    bool ghostsDirty = true;
    QPoint lastMouse;

    float sceneRadius() const
    {
        return metrics.bounds.isEmpty()
            ? float(metrics.height)
            : float(std::max(0.5 * metrics.bounds.diagonal().norm(), metrics.height));
    }

    void rebuildGhosts()
    {
        ghostBatch.clear();
        ++ghostBatch.generation;
        ghostsDirty = false;
        if (!clip)
            return;
        PoseStyle style;
        style.ghost = true;
        style.shadow = false;
        style.lowDetail = true;
        Pose p;
        for (int f : keyframes) {
            if (f < 0 || f >= clip->motion.frameCount())
                continue;
            computePose(clip->skeleton, clip->motion.values.row(f).data(), p);
            builder.appendPose(p, style, ghostBatch);
        }
    }
};

SkeletonView::SkeletonView(QWidget* parent)
    : QOpenGLWidget(parent)
    , m_impl(std::make_unique<Impl>())
{
    setMinimumSize(160, 120);
    setFocusPolicy(Qt::StrongFocus);
}

SkeletonView::~SkeletonView()
{
    // hellogl2: GL objects go while the widget's context can still be made current. The
    // context outlives this destructor (QOpenGLWidget owns it), so drop the cleanup slot too.
    if (context())
        disconnect(context(), nullptr, this, nullptr);
    if (m_impl->renderer.isInitialized() && context()) {
        makeCurrent();
        m_impl->renderer.release();
        doneCurrent();
    }
}

void SkeletonView::setClip(const Clip* clip)
{
    Impl& d = *m_impl;
    d.clip = clip;
    d.frame = 0;
    d.keyframes.clear();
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
    frameSkeleton();
}

void SkeletonView::setFrame(int frame)
{
    Impl& d = *m_impl;
    const int count = d.clip ? d.clip->motion.frameCount() : 0;
    d.frame = count > 0 ? std::clamp(frame, 0, count - 1) : 0;
    update();
}

void SkeletonView::setKeyposeFrames(const std::vector<int>& frames)
{
    m_impl->keyframes = frames;
    m_impl->ghostsDirty = true;
    update();
}

void SkeletonView::setGhostsVisible(bool on)
{
    m_impl->ghosts = on;
    update();
}

void SkeletonView::setFollowRoot(bool on)
{
    m_impl->follow = on;
    update();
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
    update();
}

void SkeletonView::zoomBy(float wheelSteps)
{
    m_impl->camera.zoom(wheelSteps);
    update();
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
    update();
}

void SkeletonView::initializeGL()
{
    Impl& d = *m_impl;
    connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        makeCurrent();
        m_impl->renderer.release();
        doneCurrent();
    });
    if (!d.renderer.initialize())
        qWarning("SkeletonView: %s", qPrintable(d.renderer.error()));
    d.gridDirty = true;
}

void SkeletonView::resizeGL(int w, int h)
{
    // Qt sets the viewport to the framebuffer size (w, h times devicePixelRatio) itself.
}

void SkeletonView::paintGL()
{
    Impl& d = *m_impl;
    // Follows the desktop theme: a light or a dark studio backdrop, not the exact window colour.
    const RenderTheme theme = palette().color(QPalette::Window).lightness() < 128
        ? RenderTheme::dark()
        : RenderTheme::light();
    QOpenGLFunctions* gl = context()->functions();
    // A solid clear, not a gradient pass: at 1600x1000 on llvmpipe every full-screen pass
    // costs several milliseconds.
    gl->glClearColor(
        theme.background.redF(), theme.background.greenF(), theme.background.blueF(), 1.f);
    gl->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (!d.renderer.isInitialized()) {
        emit frameDrawn();
        return;
    }
    if (d.gridDirty) {
        d.renderer.setGrid(gridLines(d.metrics));
        d.gridDirty = false;
    }
    if (d.ghostsDirty)
        d.rebuildGhosts();

    d.live.clear();
    if (d.clip && d.clip->motion.frameCount() > 0) {
        computePose(d.clip->skeleton, d.clip->motion.values.row(d.frame).data(), d.pose);
        d.builder.appendPose(d.pose, PoseStyle {}, d.live);
        if (d.follow && d.metrics.trackJoint < int(d.pose.positions.size())) {
            const Eigen::Vector3d& root = d.pose.positions[d.metrics.trackJoint];
            d.camera.target.setX(float(root.x()));
            d.camera.target.setZ(float(root.z()));
        }
    }

    DrawParams params;
    params.theme = theme;
    params.view = d.camera.viewMatrix();
    const float aspect = height() > 0 ? float(width()) / float(height()) : 1.f;
    params.projection = d.camera.projection(aspect, d.sceneRadius());
    params.groundY = float(d.metrics.groundY);
    const Eigen::Vector3d c = d.metrics.bounds.isEmpty()
        ? Eigen::Vector3d(Eigen::Vector3d::Zero())
        : Eigen::Vector3d(d.metrics.bounds.center());
    params.gridCenter = d.follow ? d.camera.target : QVector3D(float(c.x()), 0.f, float(c.z()));
    const float extent = float(
        d.metrics.bounds.isEmpty() ? d.metrics.height : 0.5 * d.metrics.bounds.sizes().norm());
    params.gridFadeStart = extent + 0.5f * float(d.metrics.height);
    params.gridFadeEnd = extent + 1.5f * float(d.metrics.height);
    d.renderer.draw(params, d.live, d.ghosts ? &d.ghostBatch : nullptr);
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
    update();
}

void SkeletonView::wheelEvent(QWheelEvent* event)
{
    // 120 units per notch; touchpads send smaller steps.
    m_impl->camera.zoom(float(event->angleDelta().y()) / 120.f);
    update();
    event->accept();
}

void SkeletonView::mouseDoubleClickEvent(QMouseEvent* event)
{
    frameSkeleton();
    event->accept();
}

} // namespace keypose::ui
