# UI tests, one executable per file, each linking keypose_ui:
#   label "ui" (QT_QPA_PLATFORM=offscreen, no GL): test_ranking_model (models + undo),
#     test_annotation_store (where and when edits and ground truth are written);
#   label "gl" (need a GL context: Xvfb): test_main_window (the whole window on a real clip),
#     test_clip_window (the window's data paths, issue 9, each reproduced first).
set(CMAKE_AUTOMOC ON)
function(keypose_ui_test name source label timeout)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE keypose_ui Qt6::Test)
  target_compile_definitions(${name} PRIVATE KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout})
  if(label STREQUAL "ui")
    set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
  elseif(KEYPOSE_SANITIZE)
    # As in tests/gl: LeakSanitizer cannot trace Mesa llvmpipe's threads; ASan and UBSan stay on.
    set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
endfunction()

keypose_ui_test(keypose_ui_model_tests test_ranking_model.cpp ui 120)
keypose_ui_test(keypose_ui_annotation_store_tests test_annotation_store.cpp ui 120)
keypose_ui_test(keypose_ui_window_tests test_main_window.cpp gl 300)
# It compares the screen with a snapshot: alone, so that parallel GL tests on a loaded (or
# sanitized) build cannot starve the X server between the two reads.
set_tests_properties(keypose_ui_window_tests PROPERTIES RUN_SERIAL TRUE)
keypose_ui_test(keypose_ui_clip_window_tests test_clip_window.cpp gl 300)
# Two clip documents in one process, each with its own view (issue 15; owner: docview).
keypose_ui_test(keypose_ui_clip_document_tests test_clip_document.cpp gl 300)
# The reconstruction-error curve under the speed plot (issue 18; owner: recon).
keypose_ui_test(keypose_ui_error_curve_tests test_error_curve.cpp gl 120)

# The clip view's time window (issue 17; owner: timewin): zoom, pan, follow, fit all, one range
# for every pane, ghosts in the window, thinning on a long clip; GL (Xvfb).
keypose_ui_test(keypose_ui_time_window_tests test_time_window.cpp gl 300)

# The read-only-folder case for real: tests run as root, who writes anywhere, so the store's
# test runs once more as an unprivileged user (issue 7).
find_program(SETPRIV setpriv)
execute_process(COMMAND id -u OUTPUT_VARIABLE KEYPOSE_UID OUTPUT_STRIP_TRAILING_WHITESPACE)
if(SETPRIV AND KEYPOSE_UID STREQUAL "0")
  add_test(NAME keypose_ui_annotation_store_unprivileged
    COMMAND ${SETPRIV} --reuid=nobody --regid=nogroup --clear-groups
      env HOME=/tmp QT_QPA_PLATFORM=offscreen
      $<TARGET_FILE:keypose_ui_annotation_store_tests> realReadOnlyFolder)
  set_tests_properties(keypose_ui_annotation_store_unprivileged PROPERTIES LABELS ui TIMEOUT 120)
endif()
# The background export into a read-only folder, for real (as nobody). It needs GL, so it runs
# its own X server, open to every user (-ac): nobody cannot read root's X authority file.
find_program(XVFB_RUN xvfb-run)
if(SETPRIV AND XVFB_RUN AND KEYPOSE_UID STREQUAL "0")
  add_test(NAME keypose_ui_clip_window_unprivileged
    COMMAND ${XVFB_RUN} -a -s "-ac -screen 0 1600x1000x24"
      ${SETPRIV} --reuid=nobody --regid=nogroup --clear-groups env HOME=/tmp
      $<TARGET_FILE:keypose_ui_clip_window_tests> exportToARealReadOnlyFolder)
  set_tests_properties(keypose_ui_clip_window_unprivileged PROPERTIES LABELS gl TIMEOUT 120)
  if(KEYPOSE_SANITIZE) # LeakSanitizer reports libdbus's allocations in Qt's D-Bus thread
    set_property(TEST keypose_ui_clip_window_unprivileged APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
endif()

# The clip-health dialog (owner: roles), offscreen; built from its own source so the test needs
# only keypose_core and Qt Widgets. Label "ui".
add_executable(keypose_ui_health_tests test_clip_health.cpp
  ${PROJECT_SOURCE_DIR}/ui/dialogs/clip_health_dialog.cpp)
target_link_libraries(keypose_ui_health_tests PRIVATE keypose_core Qt6::Widgets Qt6::Test)
target_include_directories(keypose_ui_health_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(keypose_ui_health_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_test(NAME keypose_ui_health_tests COMMAND keypose_ui_health_tests)
set_tests_properties(keypose_ui_health_tests PROPERTIES LABELS ui TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

# The library window (owner: libui).
include(test_library.cmake)

# Ground truth in the clip view and the method switch (issue 8; owner: gtui): the main window and
# the library window on copies of real clips, under Xvfb (label "gl"); the read-only folder once
# more as nobody (offscreen: that case needs no GL context).
add_executable(keypose_ui_ground_truth_tests test_ground_truth.cpp)
target_link_libraries(keypose_ui_ground_truth_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_ui_ground_truth_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_test(NAME keypose_ui_ground_truth_tests COMMAND keypose_ui_ground_truth_tests)
set_tests_properties(keypose_ui_ground_truth_tests PROPERTIES LABELS gl TIMEOUT 600)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_ui_ground_truth_tests APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
if(SETPRIV AND KEYPOSE_UID STREQUAL "0")
  add_test(NAME keypose_ui_ground_truth_unprivileged
    COMMAND ${SETPRIV} --reuid=nobody --regid=nogroup --clear-groups
      env HOME=/tmp QT_QPA_PLATFORM=offscreen
      $<TARGET_FILE:keypose_ui_ground_truth_tests> realReadOnlyFolder)
  set_tests_properties(keypose_ui_ground_truth_unprivileged PROPERTIES LABELS ui TIMEOUT 120)
endif()

# Issue 15's legibility defects (owner: defects15): tick labels apart at the default size, a
# near-static clip's speed axis, the contact sheet with no keyposes, the library's filter box;
# GL (Xvfb), label "gl".
keypose_ui_test(keypose_ui_legibility_tests test_legibility.cpp gl 300)
target_link_libraries(keypose_ui_legibility_tests PRIVATE keypose_library_ui)

# The windows read and write Qt's settings (recent libraries, the last library, splitters): in
# test mode one file for every test process. Tests that open a window take turns with it, so one
# test's "recent library" never becomes another's first run (ctest -j2 in CI).
set_tests_properties(keypose_ui_window_tests keypose_ui_clip_window_tests keypose_ui_clip_document_tests
  keypose_ui_error_curve_tests keypose_ui_time_window_tests keypose_ui_ground_truth_tests keypose_library_window_tests
  keypose_library_outside_tests keypose_demo_library_window_tests keypose_library_curating_tests
  keypose_ui_legibility_tests PROPERTIES RESOURCE_LOCK qt_settings)
