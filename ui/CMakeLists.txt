# The Qt side. Two targets with one job each:
#   keypose_render  GL drawing of skeletons: the 3-D view, offscreen thumbnails, the keypose strip
#   keypose_ui      models, plots, ranking, undo commands, dialogs, the clip view's parts
#                   (session/), the main window
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent PrintSupport Test)
find_package(QCustomPlotQt6 REQUIRED)
set(CMAKE_AUTOMOC ON)

# ---- keypose_render (owner: rendering) ----
# Mesh building (render/skeleton_mesh) makes no GL calls; render/skeleton_renderer is the one
# place that talks to GL, shared by the 3-D view and the offscreen thumbnails.
add_library(keypose_render STATIC
  render/gl_format.cpp
  render/headless_gl.cpp
  render/camera.cpp
  render/skeleton_mesh.cpp
  render/skeleton_renderer.cpp
  views/skeleton_view.cpp
  views/skeleton_view_impl.cpp
  views/keypose_strip.cpp
  export/thumbnail_renderer.cpp
  export/aligned_sheet.cpp
  export/thumbnail_worker.cpp
)
# EGL (libegl-dev, Mesa's libegl-mesa0): contexts with no display at all (render/headless_gl).
find_package(OpenGL REQUIRED COMPONENTS EGL)
target_link_libraries(keypose_render PUBLIC keypose_core Qt6::Widgets Qt6::OpenGL
  Qt6::OpenGLWidgets)
target_link_libraries(keypose_render PRIVATE OpenGL::EGL)
qt_add_resources(keypose_render "keypose_shaders"
  PREFIX "/shaders"
  BASE "${PROJECT_SOURCE_DIR}/shaders"
  FILES
    ${PROJECT_SOURCE_DIR}/shaders/mesh.vert
    ${PROJECT_SOURCE_DIR}/shaders/mesh.frag
    ${PROJECT_SOURCE_DIR}/shaders/grid.vert
    ${PROJECT_SOURCE_DIR}/shaders/grid.frag
    ${PROJECT_SOURCE_DIR}/shaders/shadow.vert
    ${PROJECT_SOURCE_DIR}/shaders/shadow.frag
)

# ---- keypose_ui (owner: window) ----
add_library(keypose_ui STATIC
  models/keypose_document.cpp
  models/ranking_model.cpp
  models/keypose_list_export.cpp
  commands/keypose_commands.cpp
  commands/truth_commands.cpp
  views/time_plot.cpp
  views/time_window.cpp
  views/time_overview.cpp
  views/speed_plot.cpp
  views/error_plot.cpp
  views/scale_space_plot.cpp
  views/descent_plot.cpp
  views/timeline.cpp
  views/method_overlay.cpp
  views/ranking_view.cpp
  dialogs/export_dialog.cpp
  dialogs/bvh_export_dialog.cpp
  dialogs/settings_dialog.cpp
  dialogs/clip_health_dialog.cpp
  dialogs/help_menu.cpp
  session/clip_session.cpp
  session/annotation_store.cpp
  session/playback_controller.cpp
  session/clip_actions.cpp
  session/clip_document.cpp
  session/clip_view.cpp
  session/clip_view_evaluation.cpp
  session/clip_shell.cpp
  session/bvh_export.cpp
  main_window.cpp
  ${PROJECT_SOURCE_DIR}/resources/keypose.qrc
)
set_target_properties(keypose_ui PROPERTIES AUTORCC ON)
# The user guide inside the program (Help ▸ Documentation): ":/keypose/docs/README.md", …/docs/*.md.
qt_add_resources(keypose_ui "keypose_docs"
  PREFIX "/keypose/docs"
  BASE "${PROJECT_SOURCE_DIR}"
  FILES
    ${PROJECT_SOURCE_DIR}/README.md
    ${PROJECT_SOURCE_DIR}/docs/ui.md
    ${PROJECT_SOURCE_DIR}/docs/library_ui.md
    ${PROJECT_SOURCE_DIR}/docs/library.md
    ${PROJECT_SOURCE_DIR}/docs/formats.md
    ${PROJECT_SOURCE_DIR}/docs/method.md
    ${PROJECT_SOURCE_DIR}/docs/results.md
)
target_link_libraries(keypose_ui PUBLIC keypose_core Qt6::Widgets Qt6::Concurrent
  QCustomPlotQt6::QCustomPlotQt6)
# The GL views come from keypose_render; until that target exists the window shows placeholders.
if(TARGET keypose_render)
  target_link_libraries(keypose_ui PUBLIC keypose_render)
  target_compile_definitions(keypose_ui PUBLIC KEYPOSE_HAVE_RENDER=1)
endif()

# The library window (ui/library/CMakeLists.txt, owner: libui).
add_subdirectory(library)
