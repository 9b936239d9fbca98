// The GL side of skeleton drawing, shared by the 3-D view and the offscreen thumbnails:
// compiles the shaders, uploads what SkeletonMeshBuilder produced and draws it (four
// draw calls a frame: grid, shadows, skeleton, ghosts). The caller clears the background.
#pragma once

#include "ui/render/skeleton_mesh.h"

#include <QColor>
#include <QMatrix4x4>
#include <QString>
#include <QVector3D>
#include <memory>

namespace keypose::ui {

// Colours of everything that is not the skeleton; light or dark to suit the surroundings.
struct RenderTheme {
    QColor background { 226, 229, 235 };
    QColor gridMinor { 90, 98, 112, 60 };
    QColor gridMajor { 70, 78, 92, 120 };
    QColor shadow { 20, 24, 32 };
    static RenderTheme light();
    static RenderTheme dark();
    // Dark when `background` is dark (lightness < 128).
    static RenderTheme forBackground(const QColor& background);
};

struct DrawParams {
    QMatrix4x4 view;
    QMatrix4x4 projection;
    RenderTheme theme;
    bool drawGrid = true;
    QVector3D gridCenter; // grid lines fade out around this point
    float gridFadeStart = 10.f;
    float gridFadeEnd = 20.f;
    float groundY = 0.f;
    // Which layers to draw (DrawPart bits). The 3-D view caches grid + ghosts in a texture and
    // draws only shadows + live skeleton per playback frame; everyone else draws everything.
    unsigned parts = ~0u;
    // Ghosts without their back faces: about half the fragments (see the renderer), but a
    // ghost bone's open end then shows what is behind it. For frames drawn while something
    // changes; the still picture keeps them.
    bool cullGhostBackFaces = false;
};

enum DrawPart : unsigned {
    kDrawGrid = 1u,
    kDrawShadows = 2u,
    kDrawLive = 4u,
    kDrawGhosts = 8u,
};

class SkeletonRenderer {
public:
    SkeletonRenderer();
    ~SkeletonRenderer(); // call release() first, with the context current
    SkeletonRenderer(const SkeletonRenderer&) = delete;
    SkeletonRenderer& operator=(const SkeletonRenderer&) = delete;

    // With a 3.3 core context current. False (see error()) if a shader fails to build.
    bool initialize();
    bool isInitialized() const;
    QString error() const;
    void setGrid(const std::vector<float>& lines);
    // `ghosts` may be null; it is uploaded again only when its generation changed. Sets the GL
    // state it needs.
    void draw(const DrawParams& params, const InstanceBatch& live, const InstanceBatch* ghosts);
    // Frees every GL object; with the same context current as initialize().
    void release();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace keypose::ui
