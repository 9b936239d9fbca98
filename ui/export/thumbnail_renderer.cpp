// Offscreen thumbnails: the same SkeletonRenderer as the 3-D view, drawn into a multisampled
// framebuffer object on an offscreen surface, then resolved into a plain one and read back.
#include "ui/export/thumbnail_renderer.h"

#include "core/kinematics/forward_kinematics.h"
#include "ui/render/camera.h"
#include "ui/render/gl_format.h"
#include "ui/render/skeleton_mesh.h"
#include "ui/render/skeleton_renderer.h"

#include <QDir>
#include <QFileInfo>
#include <QGuiApplication>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions>
#include <QPainter>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace keypose::ui {

struct ThumbnailRenderer::Impl {
    QOpenGLContext context;
    QOffscreenSurface surface;
    SkeletonRenderer renderer;
    std::unique_ptr<QOpenGLFramebufferObject> msaa;
    std::unique_ptr<QOpenGLFramebufferObject> resolved;
    // Per-clip state, rebuilt when another clip (or a changed one) is rendered.
    const Clip* clip = nullptr;
    int clipFrames = -1;
    int clipJoints = -1;
    SceneMetrics metrics;
    SkeletonMeshBuilder builder;
    Pose pose;
    InstanceBatch batch;

    void prepareClip(const Clip& c)
    {
        if (clip == &c && clipFrames == c.motion.frameCount()
            && clipJoints == c.skeleton.jointCount())
            return;
        clip = &c;
        clipFrames = c.motion.frameCount();
        clipJoints = c.skeleton.jointCount();
        metrics = measureClip(c);
        builder = SkeletonMeshBuilder(c.skeleton, metrics);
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
};

ThumbnailRenderer::ThumbnailRenderer()
    : m_impl(std::make_unique<Impl>())
{
    if (!QGuiApplication::instance())
        throw std::runtime_error("thumbnail: needs a QGuiApplication");
    Impl& d = *m_impl;
    d.context.setFormat(surfaceFormat());
    if (!d.context.create())
        throw std::runtime_error("thumbnail: cannot create an OpenGL 3.3 context");
    d.surface.setFormat(d.context.format());
    d.surface.create();
    if (!d.surface.isValid() || !d.context.makeCurrent(&d.surface))
        throw std::runtime_error("thumbnail: cannot make an offscreen OpenGL surface current");
    const QSurfaceFormat got = d.context.format();
    if (got.majorVersion() * 10 + got.minorVersion() < 33) {
        d.context.doneCurrent();
        throw std::runtime_error("thumbnail: OpenGL 3.3 is not available");
    }
    if (!d.renderer.initialize()) {
        const QString error = d.renderer.error();
        d.renderer.release();
        d.context.doneCurrent();
        throw std::runtime_error("thumbnail: " + error.toStdString());
    }
    d.context.doneCurrent();
}

ThumbnailRenderer::~ThumbnailRenderer()
{
    Impl& d = *m_impl;
    if (d.context.makeCurrent(&d.surface)) {
        d.renderer.release();
        d.msaa.reset();
        d.resolved.reset();
        d.context.doneCurrent();
    }
}

QImage ThumbnailRenderer::render(const Clip& clip, int frame, const ThumbnailOptions& options)
{
    Impl& d = *m_impl;
    const QSize size
        = options.size.isValid() && !options.size.isEmpty() ? options.size : QSize(320, 320);
    if (!d.context.makeCurrent(&d.surface))
        throw std::runtime_error("thumbnail: cannot make the OpenGL context current");
    d.prepareClip(clip);
    d.prepareTargets(size);

    d.batch.clear();
    const bool hasPose = clip.skeleton.jointCount() > 0 && clip.motion.frameCount() > 0;
    if (hasPose) {
        const int f = std::clamp(frame, 0, clip.motion.frameCount() - 1);
        computePose(clip.skeleton, clip.motion.values.row(f).data(), d.pose);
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
    lo.y() = std::min(lo.y(), d.metrics.groundY);
    box = Eigen::AlignedBox3d(lo, hi);
    const Eigen::Vector3d c = box.center();
    const float aspect = float(size.width()) / float(size.height());
    OrbitCamera camera;
    QMatrix4x4 view;
    if (options.sideView) {
        // Eye on the side where travel runs left to right: eye offset n = travel × up.
        const Eigen::Vector3d n = d.metrics.travel.cross(Eigen::Vector3d::UnitY()).normalized();
        const QVector3D dir(float(-n.x()), -0.22f, float(-n.z()));
        // The side view sees the box's travel-up face: fit that rectangle, not the sphere.
        const Eigen::Vector3d sz = box.sizes();
        const double across
            = std::abs(sz.x() * d.metrics.travel.x()) + std::abs(sz.z() * d.metrics.travel.z());
        const float halfW = float(0.5 * std::max(across, 1e-6));
        // At least the standing height, so a crouch is not blown up: thumbnails of one clip
        // share a scale unless a pose is larger than the body (arms up, a lying pose).
        const float halfH = float(std::max(0.5 * sz.y(), 0.55 * d.metrics.height));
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
        = float(std::max(0.5 * d.metrics.bounds.diagonal().norm(), d.metrics.height));

    DrawParams params;
    params.view = view;
    params.projection = camera.projection(aspect, radius);
    params.theme = RenderTheme::forBackground(options.background);
    params.groundY = float(d.metrics.groundY);
    params.gridCenter = QVector3D(float(c.x()), params.groundY, float(c.z()));
    params.gridFadeStart = float(0.8 * d.metrics.height);
    params.gridFadeEnd = float(2.0 * d.metrics.height);

    d.msaa->bind();
    QOpenGLFunctions* gl = d.context.functions();
    gl->glViewport(0, 0, size.width(), size.height());
    const QColor bg = options.background;
    gl->glClearColor(bg.redF(), bg.greenF(), bg.blueF(), options.transparent ? 0.f : 1.f);
    gl->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    d.renderer.draw(params, d.batch, nullptr);
    d.msaa->release();
    QOpenGLFramebufferObject::blitFramebuffer(d.resolved.get(), d.msaa.get());
    QImage image = d.resolved->toImage(true);
    d.context.doneCurrent();
    return options.transparent ? image.convertToFormat(QImage::Format_ARGB32)
                               : image.convertToFormat(QImage::Format_RGB32);
}

QStringList exportThumbnails(const Clip& clip, const std::vector<int>& frames, const QString& dir,
    const ThumbnailOptions& options, bool sheet)
{
    QDir out(dir);
    if (!out.exists() && !QDir().mkpath(dir))
        throw std::runtime_error("cannot create directory " + dir.toStdString());
    ThumbnailRenderer renderer;
    // Name: "<clipbase>_<frame>.png", the 0-based motion row zero-padded to the digit count of
    // the clip's last row (07_01.bvh with 317 frames: "07_01_056.png"), so names sort by time.
    const QString base = QFileInfo(QString::fromStdString(clip.path)).completeBaseName();
    const int lastRow = std::max(0, clip.motion.frameCount() - 1);
    const int digits = int(QString::number(lastRow).size());
    QStringList written;
    std::vector<QImage> images;
    for (int f : frames) {
        const QImage image = renderer.render(clip, f, options);
        const QString path
            = out.filePath(QStringLiteral("%1_%2.png").arg(base).arg(f, digits, 10, QChar('0')));
        if (!image.save(path, "PNG"))
            throw std::runtime_error("cannot write " + path.toStdString());
        written << path;
        images.push_back(image);
    }
    if (sheet) {
        // Contact sheet: up to 6 columns, each cell the thumbnail with "frame N · t s" below.
        const int n = int(images.size());
        const int cols = std::clamp(int(std::ceil(std::sqrt(double(std::max(n, 1))))), 1, 6);
        const int rows = std::max(1, (n + cols - 1) / cols);
        const QSize cell
            = options.size.scaled(QSize(256, 256), Qt::KeepAspectRatio).boundedTo(options.size);
        const int label = 30, pad = 10, title = 36;
        QImage page(pad + cols * (cell.width() + pad),
            title + pad + rows * (cell.height() + label + pad), QImage::Format_RGB32);
        page.fill(QColor(250, 250, 248));
        QPainter p(&page);
        p.setRenderHint(QPainter::Antialiasing);
        p.setRenderHint(QPainter::SmoothPixmapTransform);
        QFont font = p.font();
        font.setPixelSize(16);
        font.setBold(true);
        p.setFont(font);
        p.setPen(QColor(40, 44, 52));
        p.drawText(QRect(pad, 0, page.width() - 2 * pad, title), Qt::AlignVCenter | Qt::AlignLeft,
            QStringLiteral("%1 — %2 keyposes").arg(QString::fromStdString(clip.name())).arg(n));
        font.setPixelSize(13);
        font.setBold(false);
        p.setFont(font);
        for (int i = 0; i < n; ++i) {
            const int x = pad + (i % cols) * (cell.width() + pad);
            const int y = title + pad + (i / cols) * (cell.height() + label + pad);
            const QRect r(x, y, cell.width(), cell.height());
            p.fillRect(r, options.background);
            p.drawImage(r, images[i]);
            p.setPen(QColor(200, 202, 208));
            p.drawRect(r.adjusted(0, 0, -1, -1));
            p.setPen(QColor(40, 44, 52));
            const double t = frames[i] * clip.motion.frameTime;
            p.drawText(QRect(x, y + cell.height(), cell.width(), label), Qt::AlignCenter,
                QStringLiteral("frame %1 · %2 s").arg(frames[i]).arg(t, 0, 'f', 2));
        }
        p.end();
        const QString path = out.filePath(QStringLiteral("sheet.png"));
        if (!page.save(path, "PNG"))
            throw std::runtime_error("cannot write " + path.toStdString());
        written << path;
    }
    return written;
}

} // namespace keypose::ui
