#include "ui/views/skeleton_view_impl.h"

namespace keypose::ui {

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

}  // namespace keypose::ui
