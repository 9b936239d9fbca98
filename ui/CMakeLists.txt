# The Qt side. Two targets with one job each:
#   keypose_render  GL drawing of skeletons: the 3-D view, offscreen thumbnails, the keypose strip
#   keypose_ui      models, plots, ranking, undo commands, dialogs, the main window
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent Test)
find_package(QCustomPlotQt6 REQUIRED)
set(CMAKE_AUTOMOC ON)

# ---- keypose_render (owner: rendering) ----

# ---- keypose_ui (owner: window) ----
