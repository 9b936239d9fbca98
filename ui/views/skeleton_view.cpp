#include "ui/views/skeleton_view.h"

#include "core/kinematics/forward_kinematics.h"
#include "ui/render/camera.h"
#include "ui/render/gl_format.h"
#include "ui/render/skeleton_mesh.h"
#include "ui/render/skeleton_renderer.h"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLFramebufferObject>
#include <QTimer>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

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

    // Speed under a software rasteriser (Mesa llvmpipe at 1600x1000, see docs/rendering.md):
    // (1) progressive antialiasing: the widget itself has no multisampling; frames drawn while
    // something changes go straight into its framebuffer, and once the picture has been still
    // for kRestMs one more frame is drawn into a multisampled FBO and resolved into it.
    // (2) layer cache: grid and ghosts only change with the camera, the size, the theme or the
    // keyposes, so while playing they are drawn once into `layer` and copied per frame.
    // KEYPOSE_PROGRESSIVE_AA=0 / KEYPOSE_VIEW_CACHE=0 turn either off (benchmarks; a real GPU);
    // KEYPOSE_VIEW_CACHE=full copies the whole layer each frame (see holdsLayer).
    static constexpr int kRestMs = 150;
    bool progressive = true;
    bool cacheEnabled = true;
    bool partialRestore = true;
    int stillSamples = 4; // MSAA of the picture at rest: viewSampleCount() (KEYPOSE_MSAA)
    bool changed = true; // something changed since the last paint: draw a fast frame
    bool lastWasStill = false;
    QTimer restTimer;
    std::unique_ptr<QOpenGLFramebufferObject> layer; // grid + ghosts, colour + depth
    std::unique_ptr<QOpenGLFramebufferObject> msaa; // the still frame, resolved into the widget
    // What the layer shows; it is valid while this matches the frame being drawn.
    struct LayerKey {
        QMatrix4x4 view, projection;
        QSize size;
        QRgb background = 0;
        std::uint64_t ghostGeneration = 0;
        bool ghosts = false;
        QVector3D gridCenter;
        bool operator==(const LayerKey& o) const
        {
            return view == o.view && projection == o.projection && size == o.size
                && background == o.background && ghostGeneration == o.ghostGeneration
                && ghosts == o.ghosts && gridCenter == o.gridCenter;
        }
    };
    LayerKey layerKey, previousKey;
    bool layerValid = false;
    // The widget's framebuffer is kept between frames (PartialUpdate). While it holds the
    // layer plus the live pose inside `liveRect` (GL pixels), the next cached frame restores
    // only that rectangle from the layer instead of copying the whole picture: on llvmpipe a
    // full-screen copy is a full-screen shader pass.
    bool holdsLayer = false;
    GLuint heldTarget = 0;
    QRect liveRect;

    // Screen rectangle (GL pixels, origin bottom left) that covers the live pose and its
    // shadows, or the whole view when a vertex is behind the camera.
    QRect liveBounds(const QMatrix4x4& vp, float groundY, const QSize& size) const
    {
        const float* m = vp.constData(); // column-major
        float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
        bool behind = false;
        const auto add = [&](float x, float y, float z) {
            const float w = m[3] * x + m[7] * y + m[11] * z + m[15];
            if (w <= 1e-6f) {
                behind = true;
                return;
            }
            const float cx = (m[0] * x + m[4] * y + m[8] * z + m[12]) / w;
            const float cy = (m[1] * x + m[5] * y + m[9] * z + m[13]) / w;
            x0 = std::min(x0, cx);
            x1 = std::max(x1, cx);
            y0 = std::min(y0, cy);
            y1 = std::max(y1, cy);
        };
        const std::vector<float>& v = live.vertices;
        for (std::size_t i = 0; i + 2 < v.size(); i += InstanceBatch::kVertexStride)
            add(v[i], v[i + 1], v[i + 2]);
        const std::vector<float>& sv = live.shadowVertices;
        for (std::size_t i = 0; i + 1 < sv.size(); i += InstanceBatch::kShadowStride)
            add(sv[i], groundY, sv[i + 1]);
        const QRect all(QPoint(0, 0), size);
        if (behind)
            return all;
        if (x1 < x0)
            return {};
        // NDC to pixels, 2 px of margin for rasterisation and rounding.
        const int px0 = int(std::floor((x0 * 0.5f + 0.5f) * size.width())) - 2;
        const int py0 = int(std::floor((y0 * 0.5f + 0.5f) * size.height())) - 2;
        const int px1 = int(std::ceil((x1 * 0.5f + 0.5f) * size.width())) + 2;
        const int py1 = int(std::ceil((y1 * 0.5f + 0.5f) * size.height())) + 2;
        return QRect(QPoint(px0, py0), QPoint(px1 - 1, py1 - 1)).intersected(all);
    }

    void releaseTargets()
    {
        layer.reset();
        msaa.reset();
        layerValid = false;
    }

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
    Impl& d = *m_impl;
    d.progressive = qEnvironmentVariable("KEYPOSE_PROGRESSIVE_AA") != QLatin1String("0");
    d.cacheEnabled = qEnvironmentVariable("KEYPOSE_VIEW_CACHE") != QLatin1String("0");
    d.partialRestore = qEnvironmentVariable("KEYPOSE_VIEW_CACHE") != QLatin1String("full");
    QSurfaceFormat f = format();
    d.stillSamples = viewSampleCount();
    f.setSamples(d.progressive ? 0 : d.stillSamples); // with progressive AA: only the still frame
    setFormat(f);
    if (d.progressive && d.cacheEnabled && d.partialRestore)
        setUpdateBehavior(QOpenGLWidget::PartialUpdate); // see Impl::holdsLayer
    if (!d.progressive && d.stillSamples > 0)
        d.cacheEnabled = false; // the layer would have to be multisampled too
    d.restTimer.setSingleShot(true);
    d.restTimer.setInterval(Impl::kRestMs);
    connect(&d.restTimer, &QTimer::timeout, this, [this] {
        if (!m_impl->lastWasStill)
            update(); // not marked changed: paintGL draws the antialiased still frame
    });
}

void SkeletonView::changed()
{
    m_impl->changed = true;
    update();
}

SkeletonView::~SkeletonView()
{
    // hellogl2: GL objects go while the widget's context can still be made current. The
    // context outlives this destructor (QOpenGLWidget owns it), so drop the cleanup slot too.
    if (context())
        disconnect(context(), nullptr, this, nullptr);
    if (m_impl->renderer.isInitialized() && context()) {
        makeCurrent();
        m_impl->releaseTargets();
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
    m_impl->ghostsDirty = true;
    changed();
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

void SkeletonView::initializeGL()
{
    Impl& d = *m_impl;
    connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        makeCurrent();
        m_impl->releaseTargets();
        m_impl->renderer.release();
        doneCurrent();
    });
    if (!d.renderer.initialize())
        qWarning("SkeletonView: %s", qPrintable(d.renderer.error()));
    d.gridDirty = true;
    // A new context (first show, reparenting): nothing cached survives it.
    d.layerValid = false;
    d.holdsLayer = false;
    d.changed = true;
}

void SkeletonView::resizeGL(int, int)
{
    // Qt sets the viewport to the framebuffer size itself. A resize is a change (drag of the
    // splitter): fast frames until it stops.
    m_impl->changed = true;
    m_impl->layerValid = false;
    m_impl->holdsLayer = false;
}

void SkeletonView::paintGL()
{
    Impl& d = *m_impl;
    // Follows the desktop theme: a light or a dark studio backdrop, not the exact window colour.
    const RenderTheme theme = palette().color(QPalette::Window).lightness() < 128
        ? RenderTheme::dark()
        : RenderTheme::light();
    QOpenGLExtraFunctions* gl = context()->extraFunctions();
    const GLuint target = defaultFramebufferObject();
    const qreal dpr = devicePixelRatioF();
    const QSize size(qRound(width() * dpr), qRound(height() * dpr));
    // A solid clear, not a gradient pass: at 1600x1000 on llvmpipe every full-screen pass
    // costs several milliseconds.
    const auto clear = [&] {
        gl->glClearColor(
            theme.background.redF(), theme.background.greenF(), theme.background.blueF(), 1.f);
        gl->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    };
    if (!d.renderer.isInitialized()) {
        clear();
        emit frameDrawn();
        return;
    }
    if (d.gridDirty) {
        d.renderer.setGrid(gridLines(d.metrics));
        d.gridDirty = false;
        d.layerValid = false;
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
    const InstanceBatch* ghosts = d.ghosts ? &d.ghostBatch : nullptr;

    const bool still = d.progressive && !d.changed;
    d.changed = false;
    d.lastWasStill = still;
    const bool held = d.holdsLayer && d.heldTarget == target;
    d.holdsLayer = false; // until a cached frame below says otherwise
    if (still) {
        // At rest: the whole scene once more, antialiased.
        if (d.stillSamples > 0) {
            if (!d.msaa || d.msaa->size() != size) {
                QOpenGLFramebufferObjectFormat f;
                f.setAttachment(QOpenGLFramebufferObject::CombinedDepthStencil);
                f.setSamples(d.stillSamples);
                d.msaa = std::make_unique<QOpenGLFramebufferObject>(size, f);
            }
            d.msaa->bind();
            gl->glViewport(0, 0, size.width(), size.height());
        }
        clear();
        d.renderer.draw(params, d.live, ghosts);
        if (d.stillSamples > 0) {
            gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, d.msaa->handle());
            gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
            gl->glBlitFramebuffer(0, 0, size.width(), size.height(), 0, 0, size.width(),
                size.height(), GL_COLOR_BUFFER_BIT, GL_NEAREST);
            gl->glBindFramebuffer(GL_FRAMEBUFFER, target);
        }
        emit frameDrawn();
        return;
    }
    if (d.progressive)
        d.restTimer.start();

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
