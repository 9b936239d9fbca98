# Google Benchmark targets; bench/run prints the figures.
find_package(benchmark REQUIRED)

# Engine: BVH parsing throughput, analysis of a 2,000-frame clip (owner: lead).
add_executable(keypose_bench_core bench_core.cpp)
target_link_libraries(keypose_bench_core PRIVATE keypose_core benchmark::benchmark)
target_compile_definitions(keypose_bench_core PRIVATE KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")

# The comparison methods on a 2,000-frame clip, target <= 20 ms each (owner: methods).
add_executable(keypose_bench_methods bench_methods.cpp)
target_link_libraries(keypose_bench_methods PRIVATE keypose_core benchmark::benchmark)
target_compile_definitions(keypose_bench_methods PRIVATE KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")

# Signal: HP solves, the 144-solve bank and the 48-column position filter (owner: signal).
add_executable(keypose_bench_signal bench_signal.cpp)
target_link_libraries(keypose_bench_signal PRIVATE keypose_core benchmark::benchmark)

# Joint roles of a 200-joint skeleton, target <= 1 ms (owner: roles).
add_executable(keypose_bench_roles bench_roles.cpp)
target_link_libraries(keypose_bench_roles PRIVATE keypose_core benchmark::benchmark)
target_compile_definitions(keypose_bench_roles PRIVATE KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
# Library: pose search, listing, opening, on KEYPOSE_BENCH_LIBRARY (owner: libcore).
add_executable(keypose_bench_library bench_library.cpp)
target_link_libraries(keypose_bench_library PRIVATE keypose_library benchmark::benchmark)

# Playback benchmark of the 3-D view (an executable, run under Xvfb; owner: rendering).
if(KEYPOSE_GUI)
  # Qt's imported targets are directory-scoped: find them here too.
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGL OpenGLWidgets)
  add_executable(keypose_bench_playback bench_playback.cpp)
  target_link_libraries(keypose_bench_playback PRIVATE keypose_render)
  target_compile_definitions(keypose_bench_playback PRIVATE
    KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
  # Qt's floor: a GL surface that only clears, composed widget vs native window.
  add_executable(keypose_bench_surface bench_surface.cpp)
  target_link_libraries(keypose_bench_surface PRIVATE keypose_render)
endif()

# The window: launch to first frame, toggle-to-repaint (an executable, run under Xvfb; owner: window).
if(KEYPOSE_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGL OpenGLWidgets Concurrent PrintSupport)
  find_package(QCustomPlotQt6 REQUIRED)
  add_executable(keypose_bench_gui bench_gui.cpp)
  target_link_libraries(keypose_bench_gui PRIVATE keypose_ui)
  target_compile_definitions(keypose_bench_gui PRIVATE
    KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
endif()

# The library window: re-open to first screen, scroll stall, thumbnails/s, memory (an executable,
# run under Xvfb; owner: libui).
if(KEYPOSE_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets Concurrent Test)
  add_executable(keypose_bench_library_gui bench_library_gui.cpp)
  target_link_libraries(keypose_bench_library_gui PRIVATE keypose_library_ui Qt6::Test)
  target_compile_definitions(keypose_bench_library_gui PRIVATE
    KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
endif()

# Thumbnails/s through the library's scheduler without the window: under X and with no display
# (EGL surfaceless), side by side in bench/run (owner: headless).
if(KEYPOSE_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Gui Test)
  add_executable(keypose_bench_thumbnails bench_thumbnails.cpp)
  target_link_libraries(keypose_bench_thumbnails PRIVATE keypose_library_ui Qt6::Test)
endif()

# Reconstruction error: the clip view's per-frame curve on a 2,000-frame clip, target <= 30 ms
# (owner: recon).
add_executable(keypose_bench_reconstruction bench_reconstruction.cpp)
target_link_libraries(keypose_bench_reconstruction PRIVATE keypose_core benchmark::benchmark)
target_compile_definitions(keypose_bench_reconstruction PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
