#include "ui/render/gl_format.h"

#include <QCoreApplication>

#include <QByteArray>

namespace keypose::ui {

int viewSampleCount()
{
    // On a software rasteriser (llvmpipe) 4x multisampling at 1600x1000 costs more than the
    // whole scene, so a user without a GPU can turn the antialiasing off altogether.
    int samples = 4;
    bool ok = false;
    const int requested = qEnvironmentVariableIntValue("KEYPOSE_MSAA", &ok);
    if (ok && requested >= 0 && requested <= 16)
        samples = requested;
    return samples;
}

QSurfaceFormat surfaceFormat()
{
    QSurfaceFormat format;
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    format.setStencilBufferSize(8);
    // No multisampled windows: the default format is also the top-level window's, which Qt
    // composites the GL widgets into; a 4x window costs llvmpipe ~35 ms a frame at 1600x1000
    // for nothing (the widgets' pictures are textures). The 3-D view antialiases its still
    // frame in its own FBO (viewSampleCount()), the thumbnails theirs. KEYPOSE_PROGRESSIVE_AA=0
    // restores the former multisampled surfaces (the view then draws every frame with MSAA).
    const bool progressive = qgetenv("KEYPOSE_PROGRESSIVE_AA") != "0";
    format.setSamples(progressive ? 0 : viewSampleCount());
    format.setAlphaBufferSize(8);
    format.setSwapInterval(0); // playback speed is set by the timer, not by vsync
    return format;
}

void setDefaultSurfaceFormat()
{
    QSurfaceFormat::setDefaultFormat(surfaceFormat());
    QCoreApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
}

} // namespace keypose::ui
