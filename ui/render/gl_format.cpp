#include "ui/render/gl_format.h"

namespace keypose::ui {

QSurfaceFormat surfaceFormat()
{
    QSurfaceFormat format;
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    format.setStencilBufferSize(8);
    // MSAA 4x; KEYPOSE_MSAA=N overrides it (0 turns it off). On a software rasteriser
    // (llvmpipe) 4x multisampling at 1600x1000 costs more than the whole scene, so a user
    // without a GPU can trade the antialiasing for frame rate.
    int samples = 4;
    bool ok = false;
    const int requested = qEnvironmentVariableIntValue("KEYPOSE_MSAA", &ok);
    if (ok && requested >= 0 && requested <= 16)
        samples = requested;
    format.setSamples(samples);
    format.setAlphaBufferSize(8);
    format.setSwapInterval(0); // playback speed is set by the timer, not by vsync
    return format;
}

void setDefaultSurfaceFormat()
{
    QSurfaceFormat::setDefaultFormat(surfaceFormat());
}

} // namespace keypose::ui
