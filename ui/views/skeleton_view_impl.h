// SkeletonView's scene: what it draws (clip, frame, ghosts, grid), its GL objects and caches,
// and the drawing passes the view's paint path and grabs share. Private to ui/views.
#pragma once

#include "ui/render/camera.h"
#include "ui/render/skeleton_mesh.h"
#include "ui/render/skeleton_renderer.h"
#include "ui/views/skeleton_view.h"
#include "ui/views/view_surface.h"

#include "core/kinematics/forward_kinematics.h"

#include <QOpenGLExtraFunctions>
#include <QOpenGLFramebufferObject>
#include <QOpenGLContext>
#include <QPalette>
#include <QPoint>
#include <QRect>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace keypose::ui {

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

}  // namespace keypose::ui
