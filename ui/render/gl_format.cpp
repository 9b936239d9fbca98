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
    format.setSamples(4);
    format.setAlphaBufferSize(8);
    format.setSwapInterval(0);  // playback speed is set by the timer, not by vsync
    return format;
}

void setDefaultSurfaceFormat() { QSurfaceFormat::setDefaultFormat(surfaceFormat()); }

}  // namespace keypose::ui
