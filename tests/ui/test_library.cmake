# The library window's tests (owner: libui), included from tests/ui/CMakeLists.txt.
# test_library_model: models, filters, folder tree; offscreen, label "ui".
add_executable(keypose_library_model_tests test_library_model.cpp)
target_link_libraries(keypose_library_model_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_library_model_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
add_test(NAME keypose_library_model_tests COMMAND keypose_library_model_tests)
set_tests_properties(keypose_library_model_tests PROPERTIES LABELS ui TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

# test_library_window: the library window on a temporary copy of the shared clips; needs a GL
# context (Xvfb), label "gl".
add_executable(keypose_library_window_tests test_library_window.cpp)
target_link_libraries(keypose_library_window_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_library_window_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
add_test(NAME keypose_library_window_tests COMMAND keypose_library_window_tests)
set_tests_properties(keypose_library_window_tests PROPERTIES LABELS gl TIMEOUT 600)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_library_window_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# test_thumbnail_scheduler: the scheduler's workers on real clips; GL (Xvfb), label "gl".
keypose_ui_test(keypose_thumbnail_scheduler_tests test_thumbnail_scheduler.cpp gl 300)
target_link_libraries(keypose_thumbnail_scheduler_tests PRIVATE keypose_library_ui)

# test_library_outside: the library window while a second writer changes the same library
# (issue 14: merged, never erased); GL (Xvfb), label "gl".
add_executable(keypose_library_outside_tests test_library_outside.cpp)
target_link_libraries(keypose_library_outside_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_library_outside_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}" KEYPOSE_CLI="$<TARGET_FILE:keypose-cli>")
add_dependencies(keypose_library_outside_tests keypose-cli)
add_test(NAME keypose_library_outside_tests COMMAND keypose_library_outside_tests)
set_tests_properties(keypose_library_outside_tests PROPERTIES LABELS gl TIMEOUT 300)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_library_outside_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# test_library_curating: ratings, colour labels and tags in the library window (issue 17): keys,
# context menu, filters, a `keypose-cli tag` seen after the poll; GL (Xvfb), label "gl".
add_executable(keypose_library_curating_tests test_library_curating.cpp)
target_link_libraries(keypose_library_curating_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_library_curating_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}" KEYPOSE_CLI="$<TARGET_FILE:keypose-cli>")
add_dependencies(keypose_library_curating_tests keypose-cli)
add_test(NAME keypose_library_curating_tests COMMAND keypose_library_curating_tests)
set_tests_properties(keypose_library_curating_tests PROPERTIES LABELS gl TIMEOUT 300)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_library_curating_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# test_demo_library_window: the first run's demo library (issue 21), in this process and through
# the real `keypose` binary with a temporary HOME; GL (Xvfb), label "gl".
add_executable(keypose_demo_library_window_tests test_demo_library_window.cpp)
target_link_libraries(keypose_demo_library_window_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_demo_library_window_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}" KEYPOSE_APP="$<TARGET_FILE:keypose>")
add_dependencies(keypose_demo_library_window_tests keypose)
add_test(NAME keypose_demo_library_window_tests COMMAND keypose_demo_library_window_tests)
set_tests_properties(keypose_demo_library_window_tests PROPERTIES LABELS gl TIMEOUT 600)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_demo_library_window_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# test_help_menu: both windows' Help menu (issue 17): shortcuts listed, documentation built in;
# GL (Xvfb) for the clip window's 3-D view, label "gl".
add_executable(keypose_help_menu_tests test_help_menu.cpp)
target_link_libraries(keypose_help_menu_tests PRIVATE keypose_library_ui Qt6::Test)
add_test(NAME keypose_help_menu_tests COMMAND keypose_help_menu_tests)
set_tests_properties(keypose_help_menu_tests PROPERTIES LABELS gl TIMEOUT 120
  RESOURCE_LOCK qt_settings)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_help_menu_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# test_library_batch: multi-selection and batch actions on it (issue 17): Ctrl/Shift-click,
# Shift+arrows, Ctrl+A, curating keys on a selection, batch thumbnails / contact sheets compared
# with `keypose-cli thumbnails`, keypose lists, a missing file, Cancel; GL (Xvfb), label "gl".
add_executable(keypose_library_batch_tests test_library_batch.cpp)
target_link_libraries(keypose_library_batch_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_library_batch_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}" KEYPOSE_CLI="$<TARGET_FILE:keypose-cli>")
add_dependencies(keypose_library_batch_tests keypose-cli)
add_test(NAME keypose_library_batch_tests COMMAND keypose_library_batch_tests)
# It presses keys: it takes its turn with the other window tests (one Xvfb, one active window).
set_tests_properties(keypose_library_batch_tests PROPERTIES LABELS gl TIMEOUT 300
  RESOURCE_LOCK qt_settings)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_library_batch_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
# The batch into a read-only folder, for real (as nobody); its own X server open to every user.
if(SETPRIV AND XVFB_RUN AND KEYPOSE_UID STREQUAL "0")
  add_test(NAME keypose_library_batch_unprivileged
    COMMAND ${XVFB_RUN} -a -s "-ac -screen 0 1600x1000x24"
      ${SETPRIV} --reuid=nobody --regid=nogroup --clear-groups env HOME=/tmp
      $<TARGET_FILE:keypose_library_batch_tests> batchIntoAReadOnlyFolderFailsEachClip)
  set_tests_properties(keypose_library_batch_unprivileged PROPERTIES LABELS gl TIMEOUT 300)
  if(KEYPOSE_SANITIZE)
    set_property(TEST keypose_library_batch_unprivileged APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
endif()

# test_bvh_export (issue 16): File ▸ Export ▸ Clip as BVH / Keyposes as Keyframes in the clip
# window (edits applied, a range, Cancel, a failed write) and the library's Selection ▸ Export as
# BVH / as Keyframes; files read back against the originals. GL (Xvfb), label "gl".
add_executable(keypose_bvh_export_tests test_bvh_export.cpp)
target_link_libraries(keypose_bvh_export_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_bvh_export_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
add_test(NAME keypose_bvh_export_tests COMMAND keypose_bvh_export_tests)
set_tests_properties(keypose_bvh_export_tests PROPERTIES LABELS gl TIMEOUT 300
  RESOURCE_LOCK qt_settings)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_bvh_export_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# test_library_browse: the rest of issue 17's asset-browser items: Find Similar's options and
# the filter bar on its results, Clip ▸ Notes…, Re-analyse with Parameters… on a selection,
# hover playback; GL (Xvfb), label "gl". QSettings: with the other window tests.
add_executable(keypose_library_browse_tests test_library_browse.cpp)
target_link_libraries(keypose_library_browse_tests PRIVATE keypose_library_ui Qt6::Test)
target_compile_definitions(keypose_library_browse_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}")
add_test(NAME keypose_library_browse_tests COMMAND keypose_library_browse_tests)
set_tests_properties(keypose_library_browse_tests PROPERTIES LABELS gl TIMEOUT 400
  RESOURCE_LOCK qt_settings)
if(KEYPOSE_SANITIZE)
  set_property(TEST keypose_library_browse_tests APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
