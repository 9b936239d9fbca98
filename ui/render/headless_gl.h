// OpenGL with no display at all (no X server, no Wayland): Qt's eglfs platform on Mesa's
// surfaceless EGL platform, with contexts made here through EGL and adopted by Qt.
// eglfs makes its own contexts from window-capable EGL configs, which a surfaceless display
// has none of ("Cannot find EGLConfig"), so a renderer on this route asks headlessContext()
// instead of QOpenGLContext::create(); surfaces (QOffscreenSurface) stay Qt's (EGL pbuffers).
// docs/rendering.md, "Thumbnails with no display", says what was tried and why this.
#pragma once

#include <QSurfaceFormat>
#include <memory>

class QOpenGLContext;

namespace keypose::ui {

// True when no window system can be reached: DISPLAY and WAYLAND_DISPLAY are unset (or empty)
// and QT_QPA_PLATFORM is unset or "offscreen" (whose GL needs an X server).
bool displayMissing();

// Call before constructing the QGuiApplication: selects eglfs over surfaceless EGL (sets
// QT_QPA_PLATFORM, QT_QPA_EGLFS_*, EGL_PLATFORM in this process's environment). Also sets the
// default surface format, but shares no contexts (no AA_ShareOpenGLContexts: Qt's global share
// context would be made the eglfs way and fail). Throws std::runtime_error when no surfaceless
// EGL display can be opened (where eglfs would abort the process).
void selectHeadlessPlatform();

// True when the running QGuiApplication renders on that route (selectHeadlessPlatform() was
// called, the platform is eglfs).
bool headlessPlatform();

// A QOpenGLContext of `format`'s version and profile made on the surfaceless EGL display and
// adopted by Qt (it does not own the EGL context: the holder destroys both, Qt's first).
// Belongs to the calling thread. Throws std::runtime_error with EGL's error when it cannot.
class HeadlessContext {
public:
    explicit HeadlessContext(const QSurfaceFormat& format);
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;
    QOpenGLContext* context() const { return m_context.get(); }

private:
    void* m_display = nullptr; // EGLDisplay
    void* m_egl = nullptr; // EGLContext
    std::unique_ptr<QOpenGLContext> m_context;
};

} // namespace keypose::ui
