#include "ui/views/skeleton_view.h"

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

struct SkeletonView::Impl {
    const Clip* clip = nullptr;
    int frame = 0;
    std::vector<int> keyframes; // sorted
    std::vector<int> ghostSet; // the keyframes drawn as ghosts (ghostBatch holds them)
    double ghostWindow = kGhostWindowSeconds;
    int maxGhosts = kMaxGhosts;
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
    SurfaceKind kind = SurfaceKind::Window;
    GlSurface* surface = nullptr; // a child of the view (or of its window container)

    // Speed under a software rasteriser (Mesa llvmpipe at 1600x1000, see docs/rendering.md):
    // (1) progressive antialiasing: the surface itself has no multisampling; frames drawn while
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
    std::unique_ptr<QOpenGLFramebufferObject> msaa; // the still frame, resolved into the target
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
    // A QOpenGLWidget surface keeps its framebuffer between frames (PartialUpdate; paintScene's
    // `preserved`). While it holds the layer plus the live pose inside `liveRect` (GL pixels),
    // the next cached frame restores only that rectangle from the layer instead of copying the
    // whole picture. The native window's back buffer is undefined after a swap: full copy.
    bool holdsLayer = false;
    GLuint heldTarget = 0;
    QRect liveRect;
    PathCounts counts;
    bool capture = false;
    QImage captured;
    bool capturedStill = false;

    // Draws with `draw(gl, fbo, size, theme)` into an offscreen framebuffer at the view's size in
    // device pixels and reads it back (upright); null before the surface has a context.
    template <class Draw>
    QImage offscreen(const QWidget* view, Draw draw)
    {
        if (!surface->makeCurrent())
            return {};
        const qreal dpr = view->devicePixelRatioF();
        const QSize size(qRound(view->width() * dpr), qRound(view->height() * dpr));
        QOpenGLExtraFunctions* gl = surface->context()->extraFunctions();
        const RenderTheme theme = themeFor(view->palette());
        QOpenGLFramebufferObject fbo(size, QOpenGLFramebufferObject::CombinedDepthStencil);
        fbo.bind();
        gl->glViewport(0, 0, size.width(), size.height());
        draw(gl, fbo.handle(), size, theme);
        QImage image = fbo.toImage();
        fbo.release();
        surface->doneCurrent();
        return image;
    }

    void captureTarget(QOpenGLExtraFunctions* gl, GLuint target, QSize size, bool still)
    {
        if (!capture)
            return;
        QImage image(size, QImage::Format_RGBA8888);
        gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, target);
        gl->glPixelStorei(GL_PACK_ALIGNMENT, 4);
        gl->glReadPixels(0, 0, size.width(), size.height(), GL_RGBA, GL_UNSIGNED_BYTE,
            image.bits());
        gl->glBindFramebuffer(GL_FRAMEBUFFER, target);
        captured = image.mirrored();
        capturedStill = still;
    }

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

    static RenderTheme themeFor(const QPalette& palette);
    static void clearTarget(QOpenGLExtraFunctions* gl, const RenderTheme& theme);
    // Grid, ghosts and the live pose brought up to date; the frame's draw parameters.
    DrawParams prepare(const RenderTheme& theme, QSize size);
    void drawStill(QOpenGLExtraFunctions* gl, GLuint target, QSize size, const DrawParams& params);

    // The ghost window (docs/rendering.md): keyposes within ±ghostWindow s of the current
    // time, the centre snapped to kGhostStepSeconds so the set (and the cached layer) changes
    // once per step of playback, not every frame; at most kMaxGhosts nearest the centre.
    std::vector<int> ghostsFor(int at) const
    {
        if (!clip || ghostWindow <= 0.0)
            return keyframes;
        const double fps = clip->motion.fps();
        const double centre = std::round(at / fps / kGhostStepSeconds) * kGhostStepSeconds;
        const double lo = std::ceil((centre - ghostWindow) * fps - 1e-9);
        const double hi = std::floor((centre + ghostWindow) * fps + 1e-9);
        auto first = std::lower_bound(keyframes.begin(), keyframes.end(), lo);
        auto last = std::upper_bound(keyframes.begin(), keyframes.end(), hi);
        std::vector<int> out(first, last);
        if (int(out.size()) > maxGhosts) {
            const double c = centre * fps;
            std::stable_sort(out.begin(), out.end(),
                [c](int a, int b) { return std::abs(a - c) < std::abs(b - c); });
            out.resize(size_t(std::max(0, maxGhosts)));
            std::sort(out.begin(), out.end());
        }
        return out;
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
        for (int f : ghostSet) {
            if (f < 0 || f >= clip->motion.frameCount())
                continue;
            computePose(clip->skeleton, clip->motion.values.row(f).data(), p);
            builder.appendPose(p, style, ghostBatch);
        }
    }
};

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

RenderTheme SkeletonView::Impl::themeFor(const QPalette& palette)
{
    // Follows the desktop theme: a light or a dark studio backdrop, not the exact window colour.
    return palette.color(QPalette::Window).lightness() < 128 ? RenderTheme::dark()
                                                             : RenderTheme::light();
}

void SkeletonView::Impl::clearTarget(QOpenGLExtraFunctions* gl, const RenderTheme& theme)
{
    // A solid clear, not a gradient pass: at 1600x1000 on llvmpipe every full-screen pass
    // costs several milliseconds.
    gl->glClearColor(
        theme.background.redF(), theme.background.greenF(), theme.background.blueF(), 1.f);
    gl->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

DrawParams SkeletonView::Impl::prepare(const RenderTheme& theme, QSize size)
{
    if (gridDirty) {
        renderer.setGrid(gridLines(metrics));
        gridDirty = false;
        layerValid = false;
    }
    if (ghosts) {
        std::vector<int> wanted = ghostsFor(frame);
        if (wanted != ghostSet) {
            ghostSet = std::move(wanted);
            ghostsDirty = true;
        }
    }
    if (ghostsDirty)
        rebuildGhosts();

    live.clear();
    if (clip && clip->motion.frameCount() > 0) {
        computePose(clip->skeleton, clip->motion.values.row(frame).data(), pose);
        builder.appendPose(pose, PoseStyle {}, live);
        if (follow && metrics.trackJoint < int(pose.positions.size())) {
            const Eigen::Vector3d& root = pose.positions[metrics.trackJoint];
            camera.target.setX(float(root.x()));
            camera.target.setZ(float(root.z()));
        }
    }

    DrawParams params;
    params.theme = theme;
    params.view = camera.viewMatrix();
    const float aspect = size.height() > 0 ? float(size.width()) / float(size.height()) : 1.f;
    params.projection = camera.projection(aspect, sceneRadius());
    params.groundY = float(metrics.groundY);
    const Eigen::Vector3d c = metrics.bounds.isEmpty()
        ? Eigen::Vector3d(Eigen::Vector3d::Zero())
        : Eigen::Vector3d(metrics.bounds.center());
    params.gridCenter = follow ? camera.target : QVector3D(float(c.x()), 0.f, float(c.z()));
    const float extent
        = float(metrics.bounds.isEmpty() ? metrics.height : 0.5 * metrics.bounds.sizes().norm());
    params.gridFadeStart = extent + 0.5f * float(metrics.height);
    params.gridFadeEnd = extent + 1.5f * float(metrics.height);
    return params;
}

void SkeletonView::Impl::drawStill(
    QOpenGLExtraFunctions* gl, GLuint target, QSize size, const DrawParams& params)
{
    // The whole scene at once, antialiased: into the multisampled FBO, resolved into target.
    if (stillSamples > 0) {
        if (!msaa || msaa->size() != size) {
            QOpenGLFramebufferObjectFormat f;
            f.setAttachment(QOpenGLFramebufferObject::CombinedDepthStencil);
            f.setSamples(stillSamples);
            msaa = std::make_unique<QOpenGLFramebufferObject>(size, f);
        }
        msaa->bind();
    }
    gl->glViewport(0, 0, size.width(), size.height());
    clearTarget(gl, params.theme);
    renderer.draw(params, live, ghosts ? &ghostBatch : nullptr);
    if (stillSamples > 0) {
        gl->glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa->handle());
        gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
        gl->glBlitFramebuffer(0, 0, size.width(), size.height(), 0, 0, size.width(),
            size.height(), GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    gl->glBindFramebuffer(GL_FRAMEBUFFER, target);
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

SkeletonView::PathCounts SkeletonView::pathCounts() const
{
    return m_impl->counts;
}

void SkeletonView::setFrameCapture(bool on)
{
    m_impl->capture = on;
    if (!on)
        m_impl->captured = QImage();
}

QImage SkeletonView::capturedFrame() const
{
    return m_impl->captured;
}

bool SkeletonView::capturedFrameWasStill() const
{
    return m_impl->capturedStill;
}

bool SkeletonView::lastFrameWasStill() const
{
    return m_impl->lastWasStill;
}

QImage SkeletonView::renderUncached()
{
    Impl& d = *m_impl;
    if (!d.renderer.isInitialized())
        return {};
    return d.offscreen(this,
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
