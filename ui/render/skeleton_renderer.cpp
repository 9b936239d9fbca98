#include "ui/render/skeleton_renderer.h"

#include <QFile>
#include <QOpenGLBuffer>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>

namespace keypose::ui {

RenderTheme RenderTheme::light()
{
    return RenderTheme {};
}

RenderTheme RenderTheme::dark()
{
    RenderTheme t;
    t.background = QColor(44, 48, 56);
    t.gridMinor = QColor(170, 180, 200, 40);
    t.gridMajor = QColor(190, 200, 220, 90);
    t.shadow = QColor(0, 0, 0);
    return t;
}

RenderTheme RenderTheme::forBackground(const QColor& background)
{
    RenderTheme t = background.lightness() < 128 ? dark() : light();
    t.background = background;
    return t;
}

namespace {

QVector3D toVec(const QColor& c)
{
    return QVector3D(c.redF(), c.greenF(), c.blueF());
}
QVector4D toVec4(const QColor& c)
{
    return QVector4D(c.redF(), c.greenF(), c.blueF(), c.alphaF());
}

// A vertex array with its own vertex and index buffers.
struct Geometry {
    QOpenGLVertexArrayObject vao;
    QOpenGLBuffer vbo { QOpenGLBuffer::VertexBuffer };
    QOpenGLBuffer ibo { QOpenGLBuffer::IndexBuffer };
    int indexCount = 0;

    // `layout`: component counts of consecutive float attributes 0, 1, 2, ...
    void create(QOpenGLExtraFunctions* gl, std::initializer_list<int> layout)
    {
        vao.create();
        vao.bind();
        vbo.create();
        vbo.setUsagePattern(QOpenGLBuffer::DynamicDraw);
        vbo.bind();
        ibo.create();
        ibo.setUsagePattern(QOpenGLBuffer::DynamicDraw);
        ibo.bind();
        int stride = 0;
        for (int n : layout)
            stride += n;
        int offset = 0, location = 0;
        for (int n : layout) {
            gl->glEnableVertexAttribArray(location);
            gl->glVertexAttribPointer(location, n, GL_FLOAT, GL_FALSE, stride * int(sizeof(float)),
                reinterpret_cast<void*>(std::size_t(offset) * sizeof(float)));
            offset += n;
            ++location;
        }
        vao.release();
    }
    void upload(const std::vector<float>& vertices, const std::vector<std::uint32_t>& indices)
    {
        vbo.bind();
        vbo.allocate(vertices.data(), int(vertices.size() * sizeof(float)));
        ibo.bind(); // binds into the VAO only when it is bound; bind it for the draw below
        ibo.allocate(indices.data(), int(indices.size() * sizeof(std::uint32_t)));
        indexCount = int(indices.size());
    }
    void draw(QOpenGLExtraFunctions* gl)
    {
        if (indexCount == 0)
            return;
        vao.bind();
        gl->glDrawElements(GL_TRIANGLES, indexCount, GL_UNSIGNED_INT, nullptr);
        vao.release();
    }
    void destroy()
    {
        vao.destroy();
        vbo.destroy();
        ibo.destroy();
        indexCount = 0;
    }
};

} // namespace

struct SkeletonRenderer::Impl {
    bool initialized = false;
    QString error;
    QOpenGLShaderProgram mesh, grid, shadow;
    // Uniform locations, looked up once.
    int meshVp = -1, meshEye = -1, meshKey = -1, meshFill = -1, meshAlpha = -1;
    int gridVp = -1, gridMinor = -1, gridMajor = -1, gridCenter = -1, gridFade0 = -1,
        gridFade1 = -1;
    int shadowVp = -1, shadowGround = -1, shadowColor = -1;

    Geometry live, ghosts, shadows;
    std::uint64_t ghostGeneration = ~std::uint64_t(0);
    QOpenGLVertexArrayObject gridVao;
    QOpenGLBuffer gridVbo { QOpenGLBuffer::VertexBuffer };
    int gridVertexCount = 0;

    bool build(QOpenGLShaderProgram& program, const char* name)
    {
        const QString base = QStringLiteral(":/shaders/") + QString::fromLatin1(name);
        if (!program.addShaderFromSourceFile(QOpenGLShader::Vertex, base + ".vert")
            || !program.addShaderFromSourceFile(QOpenGLShader::Fragment, base + ".frag")
            || !program.link()) {
            error = QStringLiteral("shader %1: %2").arg(QString::fromLatin1(name), program.log());
            return false;
        }
        return true;
    }
};

SkeletonRenderer::SkeletonRenderer()
    : m_impl(std::make_unique<Impl>())
{
}

SkeletonRenderer::~SkeletonRenderer() = default;

bool SkeletonRenderer::isInitialized() const
{
    return m_impl->initialized;
}
QString SkeletonRenderer::error() const
{
    return m_impl->error;
}

bool SkeletonRenderer::initialize()
{
    Impl& d = *m_impl;
    QOpenGLContext* ctx = QOpenGLContext::currentContext();
    if (!ctx) {
        d.error = QStringLiteral("no current OpenGL context");
        return false;
    }
    QOpenGLExtraFunctions* gl = ctx->extraFunctions();
    if (!d.build(d.mesh, "mesh") || !d.build(d.grid, "grid") || !d.build(d.shadow, "shadow"))
        return false;
    d.meshVp = d.mesh.uniformLocation("u_viewProjection");
    d.meshEye = d.mesh.uniformLocation("u_eye");
    d.meshKey = d.mesh.uniformLocation("u_keyDir");
    d.meshFill = d.mesh.uniformLocation("u_fillDir");
    d.meshAlpha = d.mesh.uniformLocation("u_alphaScale");
    d.gridVp = d.grid.uniformLocation("u_viewProjection");
    d.gridMinor = d.grid.uniformLocation("u_minorColor");
    d.gridMajor = d.grid.uniformLocation("u_majorColor");
    d.gridCenter = d.grid.uniformLocation("u_center");
    d.gridFade0 = d.grid.uniformLocation("u_fadeStart");
    d.gridFade1 = d.grid.uniformLocation("u_fadeEnd");
    d.shadowVp = d.shadow.uniformLocation("u_viewProjection");
    d.shadowGround = d.shadow.uniformLocation("u_groundY");
    d.shadowColor = d.shadow.uniformLocation("u_shadowColor");

    d.live.create(gl, { 3, 3, 4 });
    d.ghosts.create(gl, { 3, 3, 4 });
    d.shadows.create(gl, { 2, 4, 2 });

    d.gridVao.create();
    d.gridVao.bind();
    d.gridVbo.create();
    d.gridVbo.bind();
    gl->glEnableVertexAttribArray(0);
    gl->glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    d.gridVao.release();

    d.initialized = true;
    return true;
}

void SkeletonRenderer::setGrid(const std::vector<float>& lines)
{
    Impl& d = *m_impl;
    if (!d.initialized)
        return;
    d.gridVbo.bind();
    d.gridVbo.allocate(lines.data(), int(lines.size() * sizeof(float)));
    d.gridVbo.release();
    d.gridVertexCount = static_cast<int>(lines.size() / 4);
}

void SkeletonRenderer::draw(
    const DrawParams& params, const InstanceBatch& live, const InstanceBatch* ghosts)
{
    Impl& d = *m_impl;
    if (!d.initialized)
        return;
    QOpenGLExtraFunctions* gl = QOpenGLContext::currentContext()->extraFunctions();
    const QMatrix4x4 vp = params.projection * params.view;
    const QMatrix4x4 inv = params.view.inverted();
    const QVector3D eye = inv.map(QVector3D(0, 0, 0));
    const QVector3D right = inv.mapVector(QVector3D(1, 0, 0)).normalized();
    const QVector3D up = inv.mapVector(QVector3D(0, 1, 0)).normalized();
    const QVector3D back = inv.mapVector(QVector3D(0, 0, 1)).normalized();

    gl->glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl->glEnable(GL_BLEND);
    gl->glDisable(GL_DEPTH_TEST);
    gl->glDepthMask(GL_FALSE);
    if (params.drawGrid && (params.parts & kDrawGrid) && d.gridVertexCount > 0) {
        d.grid.bind();
        d.grid.setUniformValue(d.gridVp, vp);
        d.grid.setUniformValue(d.gridMinor, toVec4(params.theme.gridMinor));
        d.grid.setUniformValue(d.gridMajor, toVec4(params.theme.gridMajor));
        d.grid.setUniformValue(d.gridCenter, params.gridCenter);
        d.grid.setUniformValue(d.gridFade0, params.gridFadeStart);
        d.grid.setUniformValue(d.gridFade1, params.gridFadeEnd);
        d.gridVao.bind();
        gl->glDrawArrays(GL_LINES, 0, d.gridVertexCount);
        d.gridVao.release();
    }
    // Shadows lie on the floor under everything: no depth test, the skeleton covers them.
    if ((params.parts & kDrawShadows) && live.shadowCount > 0) {
        d.shadow.bind();
        d.shadow.setUniformValue(d.shadowVp, vp);
        d.shadow.setUniformValue(d.shadowGround, params.groundY);
        d.shadow.setUniformValue(d.shadowColor, toVec(params.theme.shadow));
        d.shadows.vao.bind();
        d.shadows.upload(live.shadowVertices, live.shadowIndices);
        d.shadows.vao.release();
        d.shadows.draw(gl);
    }

    gl->glEnable(GL_DEPTH_TEST);
    gl->glDepthFunc(GL_LESS);
    gl->glDepthMask(GL_TRUE);
    gl->glDisable(GL_BLEND);
    d.mesh.bind();
    d.mesh.setUniformValue(d.meshVp, vp);
    d.mesh.setUniformValue(d.meshEye, eye);
    // Key light above and to the left of the camera, fill from the lower right.
    d.mesh.setUniformValue(d.meshKey, (0.55f * back + 0.75f * up - 0.35f * right).normalized());
    d.mesh.setUniformValue(d.meshFill, (0.6f * back - 0.2f * up + 0.75f * right).normalized());
    d.mesh.setUniformValue(d.meshAlpha, 1.f);
    if (params.parts & kDrawLive) {
        d.live.vao.bind();
        d.live.upload(live.vertices, live.indices);
        d.live.vao.release();
        d.live.draw(gl);
    }

    if ((params.parts & kDrawGhosts) && ghosts && !ghosts->indices.empty()) {
        if (ghosts->generation != d.ghostGeneration) {
            d.ghosts.vao.bind();
            d.ghosts.upload(ghosts->vertices, ghosts->indices);
            d.ghosts.vao.release();
            d.ghostGeneration = ghosts->generation;
        }
        // Depth first, then colour where the depth matches: each ghost shows only its front
        // surface once (no darker overlaps at the joints), and the live pose is never hidden.
        // cullGhostBackFaces: a clip that stays in place stacks every ghost on the same pixels
        // (13_10: 26 deep), where rasterising the far sides cost llvmpipe as much as the near
        // ones (13-17 ms of a 25 ms frame). Every mesh winds its outside clockwise (spheres as
        // built, bones through their mirrored (u, dir, w) frame). Bones are open tubes: culled,
        // their ends show what is behind instead of the inside.
        if (params.cullGhostBackFaces) {
            gl->glEnable(GL_CULL_FACE);
            gl->glFrontFace(GL_CW);
            gl->glCullFace(GL_BACK);
        }
        gl->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        d.ghosts.draw(gl);
        gl->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        gl->glEnable(GL_BLEND);
        gl->glDepthMask(GL_FALSE);
        gl->glDepthFunc(GL_LEQUAL);
        d.ghosts.draw(gl);
        gl->glDepthFunc(GL_LESS);
        gl->glDepthMask(GL_TRUE);
        gl->glDisable(GL_CULL_FACE);
    }
    d.mesh.release();
}

void SkeletonRenderer::release()
{
    Impl& d = *m_impl;
    if (!d.initialized)
        return;
    d.live.destroy();
    d.ghosts.destroy();
    d.shadows.destroy();
    d.gridVao.destroy();
    d.gridVbo.destroy();
    // The shader programs are deleted with the Impl, while the context is still current.
    m_impl = std::make_unique<Impl>();
}

} // namespace keypose::ui
