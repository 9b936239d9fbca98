// Offscreen thumbnails: the same SkeletonRenderer as the 3-D view, drawn into a multisampled
// framebuffer object on an offscreen surface, then resolved into a plain one and read back.
#include "ui/export/thumbnail_renderer.h"

#include "core/kinematics/forward_kinematics.h"
#include "ui/render/camera.h"
#include "ui/render/gl_format.h"
#include "ui/render/headless_gl.h"
#include "ui/render/skeleton_mesh.h"
#include "ui/render/skeleton_renderer.h"

#include <QDir>
#include <QFileInfo>
#include <QFontMetrics>
#include <QGuiApplication>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions>
#include <QPainter>
#include <QPromise>
#include <QThread>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace keypose::ui {

struct ThumbnailRenderer::Impl {
    // Qt's own context, or with no display one adopted from EGL (headless_gl.h); declared
    // first, so that everything holding GL objects goes before it.
    std::unique_ptr<QOpenGLContext> ownContext;
    std::unique_ptr<HeadlessContext> headless;
    QOpenGLContext* context = nullptr;
    std::unique_ptr<QOffscreenSurface> ownSurface; // the default constructor's own surface
    QSurface* surface = nullptr;
    SkeletonRenderer renderer;
    std::unique_ptr<QOpenGLFramebufferObject> msaa;
    std::unique_ptr<QOpenGLFramebufferObject> resolved;
    // Per-clip state, rebuilt when another clip (or a changed one) is rendered.
    const Clip* clip = nullptr;
    int clipFrames = -1;
    int clipJoints = -1;
    SceneMetrics metrics;
    // The mesh builder of the skeleton last drawn (rebuilt for another skeleton or metrics).
    const Skeleton* builtFor = nullptr;
    int builtJoints = -1;
    double builtHeight = 0.0, builtGround = 0.0;
    SkeletonMeshBuilder builder;
    Pose pose;
    InstanceBatch batch;

    void prepareBuilder(const Skeleton& s, const SceneMetrics& m)
    {
        if (builtFor == &s && builtJoints == s.jointCount() && builtHeight == m.height
            && builtGround == m.groundY)
            return;
        builtFor = &s;
        builtJoints = s.jointCount();
        builtHeight = m.height;
        builtGround = m.groundY;
        builder = SkeletonMeshBuilder(s, m);
    }

    void prepareTargets(const QSize& size)
    {
        if (resolved && resolved->size() == size)
            return;
        QOpenGLFramebufferObjectFormat ms;
        ms.setAttachment(QOpenGLFramebufferObject::CombinedDepthStencil);
        ms.setSamples(4);
        msaa = std::make_unique<QOpenGLFramebufferObject>(size, ms);
        QOpenGLFramebufferObjectFormat plain;
        plain.setAttachment(QOpenGLFramebufferObject::NoAttachment);
        resolved = std::make_unique<QOpenGLFramebufferObject>(size, plain);
        if (!msaa->isValid() || !resolved->isValid())
            throw std::runtime_error("thumbnail: cannot create a framebuffer object");
    }

    void initialize()
    {
        if (headlessPlatform()) {
            headless = std::make_unique<HeadlessContext>(surfaceFormat());
            context = headless->context();
        } else {
            ownContext = std::make_unique<QOpenGLContext>();
            ownContext->setFormat(surfaceFormat());
            if (!ownContext->create())
                throw std::runtime_error("thumbnail: cannot create an OpenGL 3.3 context");
            context = ownContext.get();
        }
        if (!context->makeCurrent(surface))
            throw std::runtime_error("thumbnail: cannot make an offscreen OpenGL surface current");
        const QSurfaceFormat got = context->format();
        if (got.majorVersion() * 10 + got.minorVersion() < 33) {
            context->doneCurrent();
            throw std::runtime_error("thumbnail: OpenGL 3.3 is not available");
        }
        if (!renderer.initialize()) {
            const QString error = renderer.error();
            renderer.release();
            context->doneCurrent();
            throw std::runtime_error("thumbnail: " + error.toStdString());
        }
        context->doneCurrent();
    }
};

ThumbnailRenderer::ThumbnailRenderer()
    : m_impl(std::make_unique<Impl>())
{
    if (!QGuiApplication::instance())
        throw std::runtime_error("thumbnail: needs a QGuiApplication");
    Impl& d = *m_impl;
    d.ownSurface = std::make_unique<QOffscreenSurface>();
    d.ownSurface->setFormat(surfaceFormat());
    d.ownSurface->create();
    if (!d.ownSurface->isValid())
        throw std::runtime_error("thumbnail: cannot create an offscreen OpenGL surface");
    d.surface = d.ownSurface.get();
    d.initialize();
}

ThumbnailRenderer::ThumbnailRenderer(QSurface* surface)
    : m_impl(std::make_unique<Impl>())
{
    if (!QGuiApplication::instance())
        throw std::runtime_error("thumbnail: needs a QGuiApplication");
    if (!surface)
        throw std::runtime_error("thumbnail: no offscreen surface");
    m_impl->surface = surface;
    m_impl->initialize();
}

ThumbnailRenderer::~ThumbnailRenderer()
{
    Impl& d = *m_impl;
    if (d.context && d.context->isValid() && d.context->makeCurrent(d.surface)) {
        d.renderer.release();
        d.msaa.reset();
        d.resolved.reset();
        d.context->doneCurrent();
    }
}

QImage ThumbnailRenderer::render(const Clip& clip, int frame, const ThumbnailOptions& options)
{
    Impl& d = *m_impl;
    if (d.clip != &clip || d.clipFrames != clip.motion.frameCount()
        || d.clipJoints != clip.skeleton.jointCount()) {
        d.clip = &clip;
        d.clipFrames = clip.motion.frameCount();
        d.clipJoints = clip.skeleton.jointCount();
        d.metrics = measureClip(clip);
    }
    const bool hasPose = clip.skeleton.jointCount() > 0 && clip.motion.frameCount() > 0;
    const float* row = hasPose
        ? clip.motion.values.row(std::clamp(frame, 0, clip.motion.frameCount() - 1)).data()
        : nullptr;
    return render(clip.skeleton, d.metrics, row, options);
}

QImage ThumbnailRenderer::render(const Skeleton& skeleton, const SceneMetrics& metrics,
    const float* row, const ThumbnailOptions& options)
{
    Impl& d = *m_impl;
    const QSize size
        = options.size.isValid() && !options.size.isEmpty() ? options.size : QSize(320, 320);
    if (!d.context->makeCurrent(d.surface))
        throw std::runtime_error("thumbnail: cannot make the OpenGL context current");
    d.prepareBuilder(skeleton, metrics);
    d.prepareTargets(size);

    d.batch.clear();
    const bool hasPose = skeleton.jointCount() > 0 && row != nullptr;
    if (hasPose) {
        computePose(skeleton, row, d.pose);
        d.builder.appendPose(d.pose, PoseStyle {}, d.batch);
    }

    // Camera: the pose's own box (with the floor under it) seen from the side of the travel.
    Eigen::AlignedBox3d box;
    if (hasPose)
        for (int j = 0; j < static_cast<int>(d.pose.positions.size()); ++j)
            if (d.builder.isDrawn(j) && d.pose.positions[j].allFinite())
                box.extend(d.pose.positions[j]);
    if (box.isEmpty())
        box = Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, 0, -0.5), Eigen::Vector3d(0.5, 1, 0.5));
    Eigen::Vector3d lo = box.min(), hi = box.max();
    lo.y() = std::min(lo.y(), metrics.groundY);
    box = Eigen::AlignedBox3d(lo, hi);
    const Eigen::Vector3d c = box.center();
    const float aspect = float(size.width()) / float(size.height());
    OrbitCamera camera;
    QMatrix4x4 view;
    if (options.sideView) {
        // Eye on the side where travel runs left to right: eye offset n = travel × up.
        const Eigen::Vector3d n = metrics.travel.cross(Eigen::Vector3d::UnitY()).normalized();
        const QVector3D dir(float(-n.x()), -0.22f, float(-n.z()));
        // The side view sees the box's travel-up face: fit that rectangle, not the sphere.
        const Eigen::Vector3d sz = box.sizes();
        const double across
            = std::abs(sz.x() * metrics.travel.x()) + std::abs(sz.z() * metrics.travel.z());
        const float halfW = float(0.5 * std::max(across, 1e-6));
        // At least the standing height, so a crouch is not blown up: thumbnails of one clip
        // share a scale unless a pose is larger than the body (arms up, a lying pose).
        const float halfH = float(std::max(0.5 * sz.y(), 0.55 * metrics.height));
        const float r = std::max(halfH, halfW / std::max(aspect, 1e-3f)) * 1.15f;
        camera.fovYDegrees = 22.f; // narrow: little perspective between near and far limbs
        camera.lookAlong(QVector3D(float(c.x()), float(c.y()), float(c.z())), dir, r, 1.f);
        // lookAlong fits a sphere; a rectangle facing the camera needs only tan, not sin.
        camera.distance
            = r / std::tan(qDegreesToRadians(camera.fovYDegrees) * 0.5f) + float(0.5 * sz.norm());
        view = camera.viewMatrix();
    } else {
        // The 3-D view's camera: its viewing direction and field of view, aimed at this pose
        // and fitted to its box, so every keypose of a clip that travels stays in the frame
        // (the view's own target and zoom follow wherever the user left them).
        const QMatrix4x4 given = QMatrix4x4(options.viewMatrix).transposed(); // row-major ctor
        QVector3D dir = given.inverted().mapVector(QVector3D(0.f, 0.f, -1.f));
        if (dir.lengthSquared() < 1e-12f || !std::isfinite(dir.lengthSquared()))
            dir = QVector3D(0.f, -0.2f, -1.f);
        camera.fovYDegrees = std::clamp(options.fovYDegrees, 5.f, 120.f);
        camera.lookAlong(QVector3D(float(c.x()), float(c.y()), float(c.z())), dir,
            float(0.5 * box.diagonal().norm()) * 1.05f, aspect);
        view = camera.viewMatrix();
    }
    const float radius
        = float(std::max(0.5 * metrics.bounds.diagonal().norm(), metrics.height));

    DrawParams params;
    params.view = view;
    params.projection = camera.projection(aspect, radius);
    params.theme = RenderTheme::forBackground(options.background);
    params.groundY = float(metrics.groundY);
    params.gridCenter = QVector3D(float(c.x()), params.groundY, float(c.z()));
    params.gridFadeStart = float(0.8 * metrics.height);
    params.gridFadeEnd = float(2.0 * metrics.height);

    d.msaa->bind();
    QOpenGLFunctions* gl = d.context->functions();
    gl->glViewport(0, 0, size.width(), size.height());
    const QColor bg = options.background;
    gl->glClearColor(bg.redF(), bg.greenF(), bg.blueF(), options.transparent ? 0.f : 1.f);
    gl->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    d.renderer.draw(params, d.batch, nullptr);
    d.msaa->release();
    QOpenGLFramebufferObject::blitFramebuffer(d.resolved.get(), d.msaa.get());
    QImage image = d.resolved->toImage(true);
    d.context->doneCurrent();
    return options.transparent ? image.convertToFormat(QImage::Format_ARGB32)
                               : image.convertToFormat(QImage::Format_RGB32);
}

namespace {

// The contact sheet, drawn cell by cell as the images come (no image is kept): up to 6 columns,
// each cell the thumbnail with "frame N · t s" below, the clip's name on top. Cells shrink (to
// 64 px at least) so that a sheet of thousands of keyposes stays under ~64 megapixels.
class ContactSheet {
public:
    ContactSheet(const Clip& clip, int n, const ThumbnailOptions& options)
        : m_clip(clip)
        , m_background(options.background)
    {
        m_cols = std::clamp(int(std::ceil(std::sqrt(double(std::max(n, 1))))), 1, 6);
        const int rows = std::max(1, (n + m_cols - 1) / m_cols);
        QSize cell = options.size.scaled(QSize(256, 256), Qt::KeepAspectRatio)
                         .boundedTo(options.size);
        const double area = double(m_cols) * (cell.width() + kPad) * rows
            * (cell.height() + kLabel + kPad);
        if (area > 64e6)
            cell = cell.scaled(QSize(1, 1) * std::max(64, int(cell.width()
                    * std::sqrt(64e6 / area))), Qt::KeepAspectRatio);
        m_cell = cell;
        // The page is at least as wide as its title (issue 15: a clip with a long name and one
        // or no keypose had its title cut at the cell's width).
        QFont font;
        font.setPixelSize(16);
        font.setBold(true);
        const QString title = n == 0
            ? QStringLiteral("%1 — no keyposes").arg(QString::fromStdString(clip.name()))
            : QStringLiteral("%1 — %2 keyposes").arg(QString::fromStdString(clip.name())).arg(n);
        const int titleWidth = QFontMetrics(font).horizontalAdvance(title) + 2;
        m_page = QImage(std::max(kPad + m_cols * (m_cell.width() + kPad), titleWidth + 2 * kPad),
            kTitle + kPad + rows * (m_cell.height() + kLabel + kPad), QImage::Format_RGB32);
        m_page.fill(QColor(250, 250, 248));
        m_painter.begin(&m_page);
        m_painter.setRenderHint(QPainter::Antialiasing);
        m_painter.setRenderHint(QPainter::SmoothPixmapTransform);
        m_painter.setFont(font);
        m_painter.setPen(QColor(40, 44, 52));
        m_painter.drawText(QRect(kPad, 0, m_page.width() - 2 * kPad, kTitle),
            Qt::AlignVCenter | Qt::AlignLeft, title);
        font.setPixelSize(13);
        font.setBold(false);
        m_painter.setFont(font);
        if (n == 0) {
            // No keyposes (all removed, or a still clip): the one cell says so, not left blank.
            const QRect r(kPad, kTitle + kPad, m_page.width() - 2 * kPad, m_cell.height());
            m_painter.setPen(QColor(200, 202, 208));
            m_painter.drawRect(r.adjusted(0, 0, -1, -1));
            m_painter.setPen(QColor(90, 94, 102));
            m_painter.drawText(r, Qt::AlignCenter, QStringLiteral("no keyposes"));
        }
    }

    void add(int i, int frame, const QImage& image)
    {
        const int x = kPad + (i % m_cols) * (m_cell.width() + kPad);
        const int y = kTitle + kPad + (i / m_cols) * (m_cell.height() + kLabel + kPad);
        const QRect r(x, y, m_cell.width(), m_cell.height());
        m_painter.fillRect(r, m_background);
        m_painter.drawImage(r, image);
        m_painter.setPen(QColor(200, 202, 208));
        m_painter.drawRect(r.adjusted(0, 0, -1, -1));
        m_painter.setPen(QColor(40, 44, 52));
        const double t = frame * m_clip.motion.frameTime;
        m_painter.drawText(QRect(x, y + m_cell.height(), m_cell.width(), kLabel), Qt::AlignCenter,
            QStringLiteral("frame %1 · %2 s").arg(frame).arg(t, 0, 'f', 2));
    }

    QImage finish()
    {
        m_painter.end();
        return m_page;
    }

private:
    static constexpr int kLabel = 30, kPad = 10, kTitle = 36;
    const Clip& m_clip;
    QColor m_background;
    int m_cols = 1;
    QSize m_cell;
    QImage m_page;
    QPainter m_painter;
};

QStringList exportWith(ThumbnailRenderer& renderer, const Clip& clip,
    const std::vector<int>& frames, const QString& dir, const ThumbnailOptions& options,
    bool sheet, const ExportProgress& progress)
{
    QDir out(dir);
    if (!out.exists() && !QDir().mkpath(dir))
        throw std::runtime_error("cannot create directory " + dir.toStdString());
    // Name: "<clipbase>_<frame>.png", the 0-based motion row zero-padded to the digit count of
    // the clip's last row (07_01.bvh with 317 frames: "07_01_056.png"), so names sort by time.
    const QString base = QFileInfo(QString::fromStdString(clip.path)).completeBaseName();
    const int lastRow = std::max(0, clip.motion.frameCount() - 1);
    const int digits = int(QString::number(lastRow).size());
    QStringList written;
    std::unique_ptr<ContactSheet> page;
    if (sheet)
        page = std::make_unique<ContactSheet>(clip, int(frames.size()), options);
    for (size_t i = 0; i < frames.size(); ++i) {
        if (progress && !progress(int(i), int(frames.size())))
            throw std::runtime_error("export cancelled");
        const int f = frames[i];
        const QImage image = renderer.render(clip, f, options);
        const QString path
            = out.filePath(QStringLiteral("%1_%2.png").arg(base).arg(f, digits, 10, QChar('0')));
        if (!image.save(path, "PNG"))
            throw std::runtime_error("cannot write " + path.toStdString());
        written << path;
        if (page)
            page->add(int(i), f, image);
    }
    if (page) {
        const QString path = out.filePath(QStringLiteral("sheet.png"));
        if (!page->finish().save(path, "PNG"))
            throw std::runtime_error("cannot write " + path.toStdString());
        written << path;
    }
    if (progress)
        progress(int(frames.size()), int(frames.size()));
    return written;
}

} // namespace

QStringList exportThumbnails(const Clip& clip, const std::vector<int>& frames, const QString& dir,
    const ThumbnailOptions& options, bool sheet, const ExportProgress& progress)
{
    ThumbnailRenderer renderer;
    return exportWith(renderer, clip, frames, dir, options, sheet, progress);
}

QStringList exportThumbnails(ThumbnailRenderer& renderer, const Clip& clip,
    const std::vector<int>& frames, const QString& dir, const ThumbnailOptions& options,
    bool sheet, const ExportProgress& progress)
{
    return exportWith(renderer, clip, frames, dir, options, sheet, progress);
}

QFuture<QStringList> exportThumbnailsInBackground(std::shared_ptr<const Clip> clip,
    std::vector<int> frames, QString dir, ThumbnailOptions options, bool sheet,
    ExportProgress progress)
{
    // Qt's rule: the offscreen surface is made here, on the GUI thread, and released there.
    auto surface = std::make_shared<QOffscreenSurface>();
    surface->setFormat(surfaceFormat());
    surface->create();
    auto promise = std::make_shared<QPromise<QStringList>>();
    QFuture<QStringList> future = promise->future();
    promise->start();
    const bool threaded = QOpenGLContext::supportsThreadedOpenGL();
    auto job = [=]() {
        try {
            if (!clip)
                throw std::runtime_error("no clip to export");
            std::unique_ptr<ThumbnailRenderer> renderer = threaded
                ? std::make_unique<ThumbnailRenderer>(surface.get())
                : std::make_unique<ThumbnailRenderer>();
            const ExportProgress check = [&](int done, int total) {
                if (progress && !progress(done, total))
                    return false;
                return !promise->isCanceled();
            };
            promise->addResult(exportWith(*renderer, *clip, frames, dir, options, sheet, check));
        } catch (...) {
            promise->setException(std::current_exception());
        }
        promise->finish();
    };
    if (!threaded) {
        job(); // no GL on a second thread: at once, here
        return future;
    }
    QThread* thread = QThread::create(job);
    // The thread object and the surface go on the GUI thread once the export ended.
    QObject::connect(thread, &QThread::finished, qApp, [thread, surface]() mutable {
        thread->deleteLater();
        surface.reset();
    });
    thread->start();
    return future;
}

} // namespace keypose::ui
