# UI tests. test_ranking_model: models + undo, QT_QPA_PLATFORM=offscreen, label "ui".
# test_main_window: the whole window on a real clip, needs a GL context (Xvfb), label "gl".
set(CMAKE_AUTOMOC ON)
add_executable(keypose_ui_model_tests test_ranking_model.cpp)
target_link_libraries(keypose_ui_model_tests PRIVATE keypose_ui Qt6::Test)
add_test(NAME keypose_ui_model_tests COMMAND keypose_ui_model_tests)
set_tests_properties(keypose_ui_model_tests PROPERTIES LABELS ui TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
