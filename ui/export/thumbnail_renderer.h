// Offscreen rendering of poses to images (strip thumbnails, PNG export, `keypose-cli thumbnails`).
// Works with no window shown (QOffscreenSurface + framebuffer object; under Xvfb on a server).
// A renderer may live on a worker thread: create its QOffscreenSurface on the GUI thread (Qt's
// rule) and hand it to the constructor there; the context is created in the constructing thread.
#pragma once

#include "core/model/clip.h"
#include "ui/render/skeleton_mesh.h"

#include <QColor>
#include <QFuture>
#include <QImage>
#include <QSize>
#include <QString>
#include <QStringList>
#include <functional>
#include <memory>
#include <vector>

class QSurface;

namespace keypose::ui {

struct ThumbnailOptions {
    QSize size{320, 320};
    bool transparent = false;
    QColor background{245, 245, 242};
    // Automatic side view (camera perpendicular to the clip's main travel direction, fitted to
    // the pose); otherwise the viewing direction of `viewMatrix` and `fovYDegrees` (the 3-D
    // view's camera), aimed at and fitted to each pose.
    bool sideView = true;
    float viewMatrix[16] = {};  // column-major, used when !sideView
    float fovYDegrees = 40.f;
};

class ThumbnailRenderer {
public:
    ThumbnailRenderer();   // needs a QGuiApplication; throws std::runtime_error without GL
    // Draws on `surface` (borrowed, created on the GUI thread, outlives the renderer); the
    // context belongs to the thread that calls this constructor.
    explicit ThumbnailRenderer(QSurface* surface);
    ~ThumbnailRenderer();
    QImage render(const Clip& clip, int frame, const ThumbnailOptions& options);
    // The same picture from one motion row (`row`: the frame's channel values) and the clip's
    // measurements: what a worker thread needs, without the clip itself.
    QImage render(const Skeleton& skeleton, const SceneMetrics& metrics, const float* row,
        const ThumbnailOptions& options);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// Called before each image (done, total) and once at the end; returning false cancels.
using ExportProgress = std::function<bool(int done, int total)>;

// One "<clipbase>_<frame>.png" per frame in `dir` (created if missing); with `sheet` also
// "sheet.png", a contact sheet of all frames labelled with their frame numbers.
// Returns the files written. Throws std::runtime_error on failure (or when cancelled).
// The pictures depend on `options` only (size, background), never on a screen or palette.
QStringList exportThumbnails(const Clip& clip, const std::vector<int>& frames, const QString& dir,
                             const ThumbnailOptions& options, bool sheet,
                             const ExportProgress& progress = {});

// The same with `renderer` (one renderer for many clips: the library's batch export).
QStringList exportThumbnails(ThumbnailRenderer& renderer, const Clip& clip,
    const std::vector<int>& frames, const QString& dir, const ThumbnailOptions& options,
    bool sheet, const ExportProgress& progress = {});

// The same on a thread of its own, so the window keeps painting: call on the GUI thread; the
// clip is shared, so it may be replaced meanwhile. `progress` runs on the export's thread.
// The future holds the files written, or the exception; cancelling it stops before the next
// image. Without threaded GL it runs at once on the calling thread.
QFuture<QStringList> exportThumbnailsInBackground(std::shared_ptr<const Clip> clip,
    std::vector<int> frames, QString dir, ThumbnailOptions options, bool sheet,
    ExportProgress progress = {});

}  // namespace keypose::ui
