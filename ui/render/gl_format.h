// The OpenGL surface format every GL surface of the app uses (3.3 core, depth, no multisampling
// on windows) and the MSAA sample count of antialiased pictures (environment variable
// KEYPOSE_MSAA=N, default 4, 0 = off).
#pragma once

#include <QSurfaceFormat>

namespace keypose::ui {

QSurfaceFormat surfaceFormat();
// Samples of the 3-D view's still frame (its own multisampled FBO): KEYPOSE_MSAA or 4.
int viewSampleCount();
// Call before constructing the QApplication (GUI main, GL tests, benchmarks): sets the default
// format and shares GL contexts (the 3-D view and the offscreen thumbnail renderer share
// resources).
void setDefaultSurfaceFormat();

} // namespace keypose::ui
