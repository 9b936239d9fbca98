# UI tests. test_ranking_model: models + undo, QT_QPA_PLATFORM=offscreen, label "ui".
# test_main_window: the whole window on a real clip, needs a GL context (Xvfb), label "gl".
set(CMAKE_AUTOMOC ON)
add_executable(keypose_ui_model_tests test_ranking_model.cpp)
target_link_libraries(keypose_ui_model_tests PRIVATE keypose_ui Qt6::Test)
target_compile_definitions(keypose_ui_model_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
add_test(NAME keypose_ui_model_tests COMMAND keypose_ui_model_tests)
set_tests_properties(keypose_ui_model_tests PROPERTIES LABELS ui TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

add_executable(keypose_ui_window_tests test_main_window.cpp)
target_link_libraries(keypose_ui_window_tests PRIVATE keypose_ui Qt6::Test)
target_compile_definitions(keypose_ui_window_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
add_test(NAME keypose_ui_window_tests COMMAND keypose_ui_window_tests)
set_tests_properties(keypose_ui_window_tests PROPERTIES LABELS gl TIMEOUT 300)
if(KEYPOSE_SANITIZE)
  # As in tests/gl: LeakSanitizer cannot trace Mesa llvmpipe's threads; ASan and UBSan stay on.
  set_property(TEST keypose_ui_window_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# The library window (owner: libui).
include(test_library.cmake)
