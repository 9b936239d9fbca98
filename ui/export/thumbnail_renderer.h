// Offscreen rendering of poses to images (strip thumbnails, PNG export, `keypose-cli thumbnails`).
// Works with no window shown (QOffscreenSurface + framebuffer object; under Xvfb on a server).
#pragma once

#include "core/model/clip.h"

#include <QColor>
#include <QImage>
#include <QSize>
#include <QString>
#include <QStringList>
#include <memory>
#include <vector>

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
    ~ThumbnailRenderer();
    QImage render(const Clip& clip, int frame, const ThumbnailOptions& options);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// One "<clipbase>_<frame>.png" per frame in `dir` (created if missing); with `sheet` also
// "sheet.png", a contact sheet of all frames labelled with their frame numbers.
// Returns the files written. Throws std::runtime_error on failure.
QStringList exportThumbnails(const Clip& clip, const std::vector<int>& frames, const QString& dir,
                             const ThumbnailOptions& options, bool sheet);

}  // namespace keypose::ui
