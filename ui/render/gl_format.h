// The OpenGL surface format every GL surface of the app uses (3.3 core, depth, MSAA 4x;
// environment variable KEYPOSE_MSAA=N sets the sample count, 0 = off).
#pragma once

#include <QSurfaceFormat>

namespace keypose::ui {

QSurfaceFormat surfaceFormat();
// Call before constructing the QApplication (GUI main, GL tests, benchmarks).
void setDefaultSurfaceFormat();

} // namespace keypose::ui
