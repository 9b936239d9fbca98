# Google Benchmark targets; bench/run prints the figures.

# Playback benchmark of the 3-D view (an executable, run under Xvfb; owner: rendering).
if(KEYPOSE_GUI)
  # Qt's imported targets are directory-scoped: find them here too.
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGL OpenGLWidgets)
  add_executable(keypose_bench_playback bench_playback.cpp)
  target_link_libraries(keypose_bench_playback PRIVATE keypose_render)
  target_compile_definitions(keypose_bench_playback PRIVATE
    KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
endif()
