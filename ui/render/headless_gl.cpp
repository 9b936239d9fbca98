#include "ui/render/headless_gl.h"

#include "ui/render/gl_format.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <QGuiApplication>
#include <QOpenGLContext>
#include <QtGui/qopenglcontext_platform.h>
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace keypose::ui {
namespace {

// Set by selectHeadlessPlatform(): the route is ours, not a user's own eglfs set-up (KMS).
bool g_selected = false;

bool unset(const char* name)
{
    return qEnvironmentVariableIsEmpty(name);
}

std::string eglError(const char* what)
{
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(eglGetError()));
    return std::string("headless OpenGL: ") + what + " (EGL error " + code + ")";
}

} // namespace

bool displayMissing()
{
    const QByteArray platform = qgetenv("QT_QPA_PLATFORM");
    // "offscreen" alone cannot make a GL context without an X server; any other choice (a
    // user's own eglfs on KMS, vnc, ...) is left alone.
    const bool platformFree = platform.isEmpty() || platform == "offscreen";
    return unset("DISPLAY") && unset("WAYLAND_DISPLAY") && platformFree;
}

void selectHeadlessPlatform()
{
    qputenv("QT_QPA_PLATFORM", "eglfs");
    // eglfs' base integration: no KMS (there is no /dev/dri on a server), no X11.
    qputenv("QT_QPA_EGLFS_INTEGRATION", "none");
    // Mesa's EGL for EGL_DEFAULT_DISPLAY: the surfaceless platform (llvmpipe or a render node).
    qputenv("EGL_PLATFORM", "surfaceless");
    // The base integration opens a framebuffer device only to ask the screen's size, and
    // aborts without one ("Can't continue without a display"); the size is given here, so
    // any readable file will do.
    qputenv("QT_QPA_EGLFS_FB", "/dev/null");
    qputenv("QT_QPA_EGLFS_WIDTH", "1024");
    qputenv("QT_QPA_EGLFS_HEIGHT", "768");
    qputenv("QT_QPA_EGLFS_PHYSICAL_WIDTH", "270");
    qputenv("QT_QPA_EGLFS_PHYSICAL_HEIGHT", "203");
    qputenv("QT_QPA_EGLFS_DEPTH", "32");
    qputenv("QT_QPA_EGLFS_DISABLE_INPUT", "1"); // no evdev/libinput devices to open
    qputenv("QT_QPA_EGLFS_HIDECURSOR", "1");
    // eglfs aborts the process when it cannot open its display (qFatal): ask EGL first, so that
    // a machine without Mesa's EGL gets an error message instead.
    const EGLDisplay display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor))
        throw std::runtime_error(eglError("no display (DISPLAY and WAYLAND_DISPLAY are unset) "
                                          "and no surfaceless EGL display (libegl-mesa0)"));
    QSurfaceFormat::setDefaultFormat(surfaceFormat());
    g_selected = true;
}

bool headlessPlatform()
{
    return g_selected && QGuiApplication::platformName() == QLatin1String("eglfs");
}

HeadlessContext::HeadlessContext(const QSurfaceFormat& format)
{
    // With EGL_PLATFORM=surfaceless this is the display eglfs opened (EGL hands out one
    // EGLDisplay per platform and native display); Qt adopts only contexts of its display.
    const EGLDisplay display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor))
        throw std::runtime_error(eglError("no EGL display"));
    m_display = display;
    // clang-format off
    const EGLint configAttributes[] = {
        EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, // what a surfaceless display offers (no windows)
        EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
        EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
        EGL_ALPHA_SIZE, format.alphaBufferSize() > 0 ? 8 : 0,
        EGL_DEPTH_SIZE, std::max(0, format.depthBufferSize()),
        EGL_STENCIL_SIZE, std::max(0, format.stencilBufferSize()),
        EGL_NONE };
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(display, configAttributes, &config, 1, &count) || count < 1)
        throw std::runtime_error(eglError("no EGL config for an offscreen OpenGL context"));
    if (!eglBindAPI(EGL_OPENGL_API))
        throw std::runtime_error(eglError("desktop OpenGL is not available through EGL"));
    const bool core = format.profile() == QSurfaceFormat::CoreProfile;
    const EGLint contextAttributes[] = {
        EGL_CONTEXT_MAJOR_VERSION, format.majorVersion(),
        EGL_CONTEXT_MINOR_VERSION, format.minorVersion(),
        EGL_CONTEXT_OPENGL_PROFILE_MASK,
        core ? EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT : EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT,
        EGL_NONE };
    // clang-format on
    const EGLContext egl = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttributes);
    if (egl == EGL_NO_CONTEXT)
        throw std::runtime_error(eglError("cannot create an OpenGL context"));
    m_egl = egl;
    m_context.reset(QNativeInterface::QEGLContext::fromNative(egl, display));
    if (!m_context || !m_context->isValid()) {
        m_context.reset();
        eglDestroyContext(display, egl);
        m_egl = nullptr;
        throw std::runtime_error("headless OpenGL: Qt cannot adopt the EGL context");
    }
}

HeadlessContext::~HeadlessContext()
{
    m_context.reset(); // Qt's wrapper first; it does not destroy an adopted context
    if (m_egl)
        eglDestroyContext(static_cast<EGLDisplay>(m_display), static_cast<EGLContext>(m_egl));
}

} // namespace keypose::ui
