# keypose-cli: the command line; keypose: the GUI. Both thin shells over keypose_core.

# ---- keypose (owner: window) ----
if(KEYPOSE_GUI)
  # Qt's imported targets are scoped to the directory that found them (ui/): find them here too.
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent
    PrintSupport)
  find_package(QCustomPlotQt6 REQUIRED)
  add_executable(keypose main_gui.cpp)
  target_link_libraries(keypose PRIVATE keypose_ui keypose_library_ui)
  target_compile_definitions(keypose PRIVATE KEYPOSE_VERSION="${PROJECT_VERSION}")
  install(TARGETS keypose RUNTIME DESTINATION bin)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/keypose.desktop DESTINATION share/applications)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/keypose.svg
          DESTINATION share/icons/hicolor/scalable/apps)
endif()

# ---- keypose_thumbnails_cmd (owner: rendering): `keypose-cli thumbnails`, needs GL ----
if(KEYPOSE_GUI)
  # Qt's imported targets are directory-scoped (ui/ is configured after app/): find them here.
  find_package(Qt6 6.4 REQUIRED COMPONENTS Gui Widgets OpenGL OpenGLWidgets)
  add_library(keypose_thumbnails_cmd STATIC thumbnails_command.cpp)
  target_link_libraries(keypose_thumbnails_cmd PUBLIC keypose_render keypose_core keypose_library)
endif()

# ---- keypose_compare_plot (owner: compare): `keypose-cli compare --plot`, QCustomPlot offscreen ----
if(KEYPOSE_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets PrintSupport)
  find_package(QCustomPlotQt6 REQUIRED)
  add_library(keypose_compare_plot STATIC compare_plot.cpp)
  target_include_directories(keypose_compare_plot PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(keypose_compare_plot PUBLIC Qt6::Widgets Qt6::PrintSupport
    QCustomPlotQt6::QCustomPlotQt6)
endif()

# ---- keypose-cli (owner: lead) — keep this block last: it links the thumbnail command if built ----
find_package(CLI11 REQUIRED)
add_executable(keypose-cli main_cli.cpp analyze_command.cpp library_command.cpp
  eval_command.cpp compare_command.cpp demo_command.cpp export_command.cpp align_command.cpp
  cli_output.cpp clip_homes.cpp)
target_link_libraries(keypose-cli PRIVATE keypose_core keypose_library CLI11::CLI11)
if(TARGET keypose_thumbnails_cmd)
  target_link_libraries(keypose-cli PRIVATE keypose_thumbnails_cmd)
  target_compile_definitions(keypose-cli PRIVATE KEYPOSE_HAVE_THUMBNAILS=1)
endif()
if(TARGET keypose_compare_plot)
  target_link_libraries(keypose-cli PRIVATE keypose_compare_plot)
  target_compile_definitions(keypose-cli PRIVATE KEYPOSE_HAVE_COMPARE_PLOT=1)
endif()
