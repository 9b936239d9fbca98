# GL tests: QtTest with a real GL context. They need an X server (xvfb-run -a -s "-screen 0
# 1600x1000x24"); QT_QPA_PLATFORM=offscreen cannot create a GL context on this machine.
find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGL OpenGLWidgets Test)
set(CMAKE_AUTOMOC ON)
add_executable(keypose_gl_tests test_render.cpp)
target_link_libraries(keypose_gl_tests PRIVATE keypose_render Qt6::Test)
if(TARGET keypose_thumbnails_cmd)
  target_link_libraries(keypose_gl_tests PRIVATE keypose_thumbnails_cmd)
  target_compile_definitions(keypose_gl_tests PRIVATE KEYPOSE_HAVE_THUMBNAILS_CMD=1)
endif()
if(TARGET keypose-cli)
  # headlessThumbnailsMatchX runs the CLI under X and with no display.
  add_dependencies(keypose_gl_tests keypose-cli)
  target_compile_definitions(keypose_gl_tests PRIVATE KEYPOSE_CLI_PATH="$<TARGET_FILE:keypose-cli>")
endif()
target_compile_definitions(keypose_gl_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_GL_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")
add_test(NAME keypose_gl_tests COMMAND keypose_gl_tests)
# It compares what the screen shows with a grab: alone, so that another test's window on the same
# Xvfb (ctest -j2) cannot cover the one it reads (as keypose_ui_window_tests).
set_tests_properties(keypose_gl_tests PROPERTIES LABELS gl TIMEOUT 300 RUN_SERIAL TRUE)
if(KEYPOSE_SANITIZE)
  # LeakSanitizer's tracer crashes on Mesa llvmpipe's worker threads at exit ("Tracer caught
  # signal 11"); ASan and UBSan stay on, leak checking stays on for every non-GL test.
  set_property(TEST keypose_gl_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# The plots' detail (min/max per pixel column, chains in view): keypose_ui, no GL, label "ui".
if(TARGET keypose_ui)
  add_executable(keypose_plot_tests test_plot_detail.cpp)
  target_link_libraries(keypose_plot_tests PRIVATE keypose_ui Qt6::Test)
  target_compile_definitions(keypose_plot_tests PRIVATE
    KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
  add_test(NAME keypose_plot_tests COMMAND keypose_plot_tests)
  set_tests_properties(keypose_plot_tests PROPERTIES LABELS ui TIMEOUT 120
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()
