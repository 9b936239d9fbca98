#include "ui/render/skeleton_renderer.h"

#include <QFile>
#include <QOpenGLBuffer>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>

namespace keypose::ui {

RenderTheme RenderTheme::light() { return RenderTheme{}; }

RenderTheme RenderTheme::dark()
{
    RenderTheme t;
    t.backgroundTop = QColor(58, 63, 74);
    t.backgroundBottom = QColor(30, 33, 40);
    t.gridMinor = QColor(170, 180, 200, 40);
    t.gridMajor = QColor(190, 200, 220, 90);
    t.shadow = QColor(0, 0, 0);
    return t;
}

RenderTheme RenderTheme::forBackground(const QColor& background)
{
    RenderTheme t = background.lightness() < 128 ? dark() : light();
    t.backgroundTop = background.lighter(104);
    t.backgroundBottom = background.darker(110);
    return t;
}

namespace {

struct Uniforms {
    int viewProjection = -1, sphere = -1, eye = -1, keyDir = -1, fillDir = -1, alphaScale = -1;
};

QVector3D toVec(const QColor& c) { return QVector3D(c.redF(), c.greenF(), c.blueF()); }
QVector4D toVec4(const QColor& c) { return QVector4D(c.redF(), c.greenF(), c.blueF(), c.alphaF()); }

}  // namespace

struct SkeletonRenderer::Impl {
    bool initialized = false;
    QString error;
    QOpenGLShaderProgram mesh, grid, shadow, background;
    Uniforms mu;  // mesh uniform locations, cached once
    int gridVp = -1, gridMinor = -1, gridMajor = -1, gridCenter = -1, gridFade0 = -1,
        gridFade1 = -1;
    int shadowVp = -1, shadowGround = -1, shadowColor = -1;
    int bgTop = -1, bgBottom = -1;

    QOpenGLVertexArrayObject sphereVao, cylinderVao, gridVao, shadowVao, bgVao;
    QOpenGLBuffer sphereVbo{QOpenGLBuffer::VertexBuffer}, sphereIbo{QOpenGLBuffer::IndexBuffer};
    QOpenGLBuffer cylinderVbo{QOpenGLBuffer::VertexBuffer},
        cylinderIbo{QOpenGLBuffer::IndexBuffer};
    QOpenGLBuffer quadVbo{QOpenGLBuffer::VertexBuffer};
    QOpenGLBuffer gridVbo{QOpenGLBuffer::VertexBuffer};
    // Instance streams, re-filled each frame.
    QOpenGLBuffer boneInst{QOpenGLBuffer::VertexBuffer}, jointInst{QOpenGLBuffer::VertexBuffer},
        ghostBoneInst{QOpenGLBuffer::VertexBuffer}, ghostJointInst{QOpenGLBuffer::VertexBuffer},
        shadowInst{QOpenGLBuffer::VertexBuffer};
    int sphereIndexCount = 0, cylinderIndexCount = 0, gridVertexCount = 0;

    bool build(QOpenGLShaderProgram& program, const char* name)
    {
        const QString base = QStringLiteral(":/shaders/") + QString::fromLatin1(name);
        if (!program.addShaderFromSourceFile(QOpenGLShader::Vertex, base + ".vert") ||
            !program.addShaderFromSourceFile(QOpenGLShader::Fragment, base + ".frag") ||
            !program.link()) {
            error = QStringLiteral("shader %1: %2").arg(QString::fromLatin1(name), program.log());
            return false;
        }
        return true;
    }

    void setupMesh(QOpenGLExtraFunctions* gl, QOpenGLVertexArrayObject& vao, QOpenGLBuffer& vbo,
                   QOpenGLBuffer& ibo, const UnitMesh& m, int& indexCount)
    {
        vao.create();
        vao.bind();
        vbo.create();
        vbo.bind();
        vbo.allocate(m.vertices.data(), int(m.vertices.size() * sizeof(float)));
        gl->glEnableVertexAttribArray(0);
        gl->glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
        gl->glEnableVertexAttribArray(1);
        gl->glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                                  reinterpret_cast<void*>(3 * sizeof(float)));
        ibo.create();
        ibo.bind();
        ibo.allocate(m.indices.data(), int(m.indices.size() * sizeof(std::uint32_t)));
        for (int loc = 2; loc <= 4; ++loc) {
            gl->glEnableVertexAttribArray(loc);
            gl->glVertexAttribDivisor(loc, 1);
        }
        vao.release();
        indexCount = static_cast<int>(m.indices.size());
    }

    // Points the mesh VAO's instance attributes at `inst` filled with `data`.
    void drawMesh(QOpenGLExtraFunctions* gl, QOpenGLVertexArrayObject& vao, QOpenGLBuffer& inst,
                  const std::vector<float>& data, int indexCount, bool sphere)
    {
        const int count = static_cast<int>(data.size()) / InstanceBatch::kMeshStride;
        if (count == 0)
            return;
        vao.bind();
        inst.bind();
        inst.allocate(data.data(), int(data.size() * sizeof(float)));
        const int stride = InstanceBatch::kMeshStride * sizeof(float);
        for (int k = 0; k < 3; ++k)
            gl->glVertexAttribPointer(2 + k, 4, GL_FLOAT, GL_FALSE, stride,
                                      reinterpret_cast<void*>(std::size_t(4 * k) * sizeof(float)));
        mesh.setUniformValue(mu.sphere, sphere ? 1 : 0);
        gl->glDrawElementsInstanced(GL_TRIANGLES, indexCount, GL_UNSIGNED_INT, nullptr, count);
        vao.release();
    }
};

SkeletonRenderer::SkeletonRenderer()
    : m_impl(std::make_unique<Impl>())
{
}

SkeletonRenderer::~SkeletonRenderer() = default;

bool SkeletonRenderer::isInitialized() const { return m_impl->initialized; }
QString SkeletonRenderer::error() const { return m_impl->error; }

bool SkeletonRenderer::initialize()
{
    Impl& d = *m_impl;
    QOpenGLContext* ctx = QOpenGLContext::currentContext();
    if (!ctx) {
        d.error = QStringLiteral("no current OpenGL context");
        return false;
    }
    QOpenGLExtraFunctions* gl = ctx->extraFunctions();
    if (!d.build(d.mesh, "mesh") || !d.build(d.grid, "grid") || !d.build(d.shadow, "shadow") ||
        !d.build(d.background, "background"))
        return false;
    d.mu.viewProjection = d.mesh.uniformLocation("u_viewProjection");
    d.mu.sphere = d.mesh.uniformLocation("u_sphere");
    d.mu.eye = d.mesh.uniformLocation("u_eye");
    d.mu.keyDir = d.mesh.uniformLocation("u_keyDir");
    d.mu.fillDir = d.mesh.uniformLocation("u_fillDir");
    d.mu.alphaScale = d.mesh.uniformLocation("u_alphaScale");
    d.gridVp = d.grid.uniformLocation("u_viewProjection");
    d.gridMinor = d.grid.uniformLocation("u_minorColor");
    d.gridMajor = d.grid.uniformLocation("u_majorColor");
    d.gridCenter = d.grid.uniformLocation("u_center");
    d.gridFade0 = d.grid.uniformLocation("u_fadeStart");
    d.gridFade1 = d.grid.uniformLocation("u_fadeEnd");
    d.shadowVp = d.shadow.uniformLocation("u_viewProjection");
    d.shadowGround = d.shadow.uniformLocation("u_groundY");
    d.shadowColor = d.shadow.uniformLocation("u_shadowColor");
    d.bgTop = d.background.uniformLocation("u_top");
    d.bgBottom = d.background.uniformLocation("u_bottom");

    for (QOpenGLBuffer* b : {&d.boneInst, &d.jointInst, &d.ghostBoneInst, &d.ghostJointInst,
                             &d.shadowInst}) {
        b->create();
        b->setUsagePattern(QOpenGLBuffer::StreamDraw);
    }
    d.setupMesh(gl, d.sphereVao, d.sphereVbo, d.sphereIbo, unitSphere(), d.sphereIndexCount);
    d.setupMesh(gl, d.cylinderVao, d.cylinderVbo, d.cylinderIbo, unitCylinder(),
                d.cylinderIndexCount);

    d.gridVao.create();
    d.gridVao.bind();
    d.gridVbo.create();
    d.gridVbo.bind();
    gl->glEnableVertexAttribArray(0);
    gl->glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    d.gridVao.release();

    d.shadowVao.create();
    d.shadowVao.bind();
    const float quad[] = {-1.f, -1.f, 1.f, -1.f, -1.f, 1.f, 1.f, 1.f};
    d.quadVbo.create();
    d.quadVbo.bind();
    d.quadVbo.allocate(quad, sizeof(quad));
    gl->glEnableVertexAttribArray(0);
    gl->glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    d.shadowInst.bind();
    const int stride = InstanceBatch::kShadowStride * sizeof(float);
    gl->glEnableVertexAttribArray(1);
    gl->glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride, nullptr);
    gl->glVertexAttribDivisor(1, 1);
    gl->glEnableVertexAttribArray(2);
    gl->glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<void*>(4 * sizeof(float)));
    gl->glVertexAttribDivisor(2, 1);
    d.shadowVao.release();

    d.bgVao.create();  // core profile: drawing needs a bound VAO even with no attributes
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

void SkeletonRenderer::draw(const DrawParams& params, const InstanceBatch& live,
                            const InstanceBatch* ghosts)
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
    if (params.drawBackground) {
        gl->glDisable(GL_DEPTH_TEST);
        gl->glDepthMask(GL_FALSE);
        gl->glDisable(GL_BLEND);
        d.background.bind();
        d.background.setUniformValue(d.bgTop, toVec(params.theme.backgroundTop));
        d.background.setUniformValue(d.bgBottom, toVec(params.theme.backgroundBottom));
        d.bgVao.bind();
        gl->glDrawArrays(GL_TRIANGLES, 0, 3);
        d.bgVao.release();
    }

    gl->glEnable(GL_BLEND);
    gl->glDisable(GL_DEPTH_TEST);
    gl->glDepthMask(GL_FALSE);
    if (params.drawGrid && d.gridVertexCount > 0) {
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
    if (live.shadowCount() > 0) {
        d.shadow.bind();
        d.shadow.setUniformValue(d.shadowVp, vp);
        d.shadow.setUniformValue(d.shadowGround, params.groundY);
        d.shadow.setUniformValue(d.shadowColor, toVec(params.theme.shadow));
        d.shadowVao.bind();
        d.shadowInst.bind();
        d.shadowInst.allocate(live.shadows.data(), int(live.shadows.size() * sizeof(float)));
        gl->glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, live.shadowCount());
        d.shadowVao.release();
    }

    gl->glEnable(GL_DEPTH_TEST);
    gl->glDepthFunc(GL_LESS);
    gl->glDepthMask(GL_TRUE);
    gl->glDisable(GL_BLEND);
    d.mesh.bind();
    d.mesh.setUniformValue(d.mu.viewProjection, vp);
    d.mesh.setUniformValue(d.mu.eye, eye);
    // Key light above and to the left of the camera, fill from the lower right.
    d.mesh.setUniformValue(d.mu.keyDir, (0.55f * back + 0.75f * up - 0.35f * right).normalized());
    d.mesh.setUniformValue(d.mu.fillDir, (0.6f * back - 0.2f * up + 0.75f * right).normalized());
    d.mesh.setUniformValue(d.mu.alphaScale, 1.f);
    d.drawMesh(gl, d.cylinderVao, d.boneInst, live.bones, d.cylinderIndexCount, false);
    d.drawMesh(gl, d.sphereVao, d.jointInst, live.joints, d.sphereIndexCount, true);

    if (ghosts && (ghosts->boneCount() > 0 || ghosts->jointCount() > 0)) {
        // Translucent, no depth writes: ghosts never hide each other or the live pose.
        gl->glEnable(GL_BLEND);
        gl->glDepthMask(GL_FALSE);
        d.drawMesh(gl, d.cylinderVao, d.ghostBoneInst, ghosts->bones, d.cylinderIndexCount, false);
        d.drawMesh(gl, d.sphereVao, d.ghostJointInst, ghosts->joints, d.sphereIndexCount, true);
        gl->glDepthMask(GL_TRUE);
    }
    d.mesh.release();
}

void SkeletonRenderer::release()
{
    Impl& d = *m_impl;
    if (!d.initialized)
        return;
    for (QOpenGLVertexArrayObject* v : {&d.sphereVao, &d.cylinderVao, &d.gridVao, &d.shadowVao,
                                        &d.bgVao})
        v->destroy();
    for (QOpenGLBuffer* b : {&d.sphereVbo, &d.sphereIbo, &d.cylinderVbo, &d.cylinderIbo,
                             &d.quadVbo, &d.gridVbo, &d.boneInst, &d.jointInst, &d.ghostBoneInst,
                             &d.ghostJointInst, &d.shadowInst})
        b->destroy();
    // The shader programs are deleted with the Impl, while the context is still current.
    m_impl = std::make_unique<Impl>();
}

}  // namespace keypose::ui
