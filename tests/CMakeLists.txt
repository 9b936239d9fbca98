find_package(GTest REQUIRED)
include(GoogleTest)

# Core tests: GoogleTest, no Qt. Label "core".
add_executable(keypose_core_tests
  core/test_main.cpp
  core/test_bvh.cpp
  core/test_asf_amc.cpp
  core/test_c3d.cpp
  core/test_gltf.cpp
  core/test_fbx.cpp
  core/test_reader_registry.cpp
  core/test_alignment.cpp
  core/test_kinematics.cpp
  core/test_malformed.cpp
  core/test_text_reader.cpp
  core/test_hp_filter.cpp
  core/test_extrema.cpp
  core/test_scales.cpp
  core/test_matching.cpp
  core/test_ward_mojena.cpp
  core/test_demo_clip.cpp
  core/test_demo_library.cpp
  core/test_roles.cpp
  core/test_roles_variants.cpp
  core/test_roles_patterns.cpp
  core/test_role_mapping_store.cpp
  core/test_edit_script.cpp
  core/test_fuzz_corpus.cpp
  core/test_json_readers.cpp
  core/test_extractor.cpp
  core/test_steps.cpp
  core/test_engine_edges.cpp
  core/test_evaluation.cpp
  core/test_evaluation_truth.cpp
  core/test_evaluation_curve.cpp
  core/test_directional.cpp
  core/test_comparison_methods.cpp
  core/test_reconstruction.cpp
  core/test_clip_export.cpp
  core/test_presets.cpp
  core/test_edit_merge.cpp
  core/test_safe_open.cpp
  core/test_folder_home.cpp
)
# The fuzz harnesses' bodies (tests/fuzz/targets.h): the fuzz binaries and the corpus test share
# them, so the corpus in tests/data/fuzz runs in every build, not only under KEYPOSE_FUZZ.
add_library(keypose_fuzz_targets STATIC fuzz/targets.cpp)
target_link_libraries(keypose_fuzz_targets PUBLIC keypose_core)

target_link_libraries(keypose_core_tests PRIVATE keypose_core keypose_fuzz_targets GTest::gtest
  ${KEYPOSE_XXHASH_LIB})
target_compile_definitions(keypose_core_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  KEYPOSE_DEFAULT_REFERENCE_DIR="${KEYPOSE_REFERENCE_DIR}")
# The folder home's read-only case for real: tests run as root, who writes anywhere (issue 15);
# as root it runs only as an unprivileged user (below), not as a skipped test among the others.
find_program(KEYPOSE_SETPRIV setpriv)
execute_process(COMMAND id -u OUTPUT_VARIABLE KEYPOSE_CORE_UID OUTPUT_STRIP_TRAILING_WHITESPACE)
if(KEYPOSE_SETPRIV AND KEYPOSE_CORE_UID STREQUAL "0")
  gtest_discover_tests(keypose_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60
    TEST_FILTER "-FolderHomeTest.RealReadOnlyFolder")
else()
  gtest_discover_tests(keypose_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)
endif()
if(KEYPOSE_SETPRIV AND KEYPOSE_CORE_UID STREQUAL "0")
  add_test(NAME keypose_folder_home_unprivileged
    COMMAND ${KEYPOSE_SETPRIV} --reuid=nobody --regid=nogroup --clear-groups env HOME=/tmp
      $<TARGET_FILE:keypose_core_tests> --gtest_filter=FolderHomeTest.RealReadOnlyFolder)
  set_tests_properties(keypose_folder_home_unprivileged PROPERTIES LABELS core TIMEOUT 60)
endif()

# FBX round trip through Blender (BVH -> FBX at test time, tests/scripts/bvh_to_fbx_blender.py).
# Label "blender"; a missing Blender fails under CI=true.
add_executable(keypose_blender_tests core/test_main.cpp core/test_fbx_blender.cpp)
target_link_libraries(keypose_blender_tests PRIVATE keypose_core GTest::gtest)
target_compile_definitions(keypose_blender_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  KEYPOSE_TEST_SCRIPTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts")
gtest_discover_tests(keypose_blender_tests PROPERTIES LABELS blender DISCOVERY_TIMEOUT 60
  TIMEOUT 600)

# keypose-cli end to end on real clips and broken variants made at test time. Label "cli".
add_test(NAME cli_end_to_end
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_end_to_end PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")

# Every shared clip against the Python reference implementation (stage by stage). Label "reference".
add_test(NAME reference_agreement
  COMMAND ${PROJECT_SOURCE_DIR}/script/compare-reference --cli $<TARGET_FILE:keypose-cli> --check)
set_tests_properties(reference_agreement PROPERTIES LABELS reference TIMEOUT 600
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR};KEYPOSE_REFERENCE_DIR=${KEYPOSE_REFERENCE_DIR}")

if(KEYPOSE_FUZZ)
  add_subdirectory(fuzz)
endif()

# GL tests (QtTest under Xvfb): rendering, thumbnails, the 3-D view. Label "gl".
if(KEYPOSE_GUI)
  # Qt's imported targets are scoped to the directory that found them (ui/): find them here too.
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent
    PrintSupport Test)
  find_package(QCustomPlotQt6 REQUIRED)
  add_subdirectory(gl)
  add_subdirectory(ui)  # Model tests (offscreen, label "ui") and the window test (label "gl")
endif()

# The library index (core/library) on temporary copies of the shared clips. Label "core".
find_package(SQLite3 REQUIRED)
add_executable(keypose_library_tests core/test_main.cpp core/test_library.cpp
  core/test_library_truth.cpp core/test_library_store.cpp core/test_library_paths.cpp
  core/test_library_parts.cpp
  core/test_library_home.cpp)
target_link_libraries(keypose_library_tests PRIVATE keypose_library SQLite::SQLite3 GTest::gtest)
target_sources(keypose_library_tests PRIVATE core/test_analysis_codec.cpp)
target_compile_definitions(keypose_library_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(keypose_library_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# The team library on PostgreSQL (issue 20): a throwaway server for the tests that need it,
# started once per ctest run (fixture "pg": initdb as uid 65534, a Unix socket in the build
# folder, no TCP port) and stopped at the end; the tests get it in $KEYPOSE_PG_URL.
set(KEYPOSE_PG_DIR "${CMAKE_BINARY_DIR}/pgtest")
set(KEYPOSE_PG_URL "postgresql://keypose@/postgres?host=${KEYPOSE_PG_DIR}") # no spaces: one ENVIRONMENT item
add_test(NAME pg_server_start
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/pg_test_server.sh start ${KEYPOSE_PG_DIR})
set_tests_properties(pg_server_start PROPERTIES FIXTURES_SETUP pg LABELS core TIMEOUT 60)
add_test(NAME pg_server_stop
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/pg_test_server.sh stop ${KEYPOSE_PG_DIR})
set_tests_properties(pg_server_stop PROPERTIES FIXTURES_CLEANUP pg LABELS core TIMEOUT 60)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_LIBPQ REQUIRED IMPORTED_TARGET libpq)
add_executable(keypose_library_pg_tests core/test_main.cpp core/test_library_pg.cpp)
target_link_libraries(keypose_library_pg_tests PRIVATE keypose_library PkgConfig::TEST_LIBPQ
  GTest::gtest)
target_compile_definitions(keypose_library_pg_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  KEYPOSE_PG_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/scripts/pg_test_server.sh")
gtest_discover_tests(keypose_library_pg_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core
  FIXTURES_REQUIRED pg ENVIRONMENT "KEYPOSE_PG_URL=${KEYPOSE_PG_URL}")

add_test(NAME cli_library_server
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_library_server_cli.py
    $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_library_server PROPERTIES LABELS cli TIMEOUT 300 FIXTURES_REQUIRED pg
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR};KEYPOSE_PG_URL=${KEYPOSE_PG_URL}")

# The library sub-commands end to end: read-only folder as an unprivileged user (setpriv), two
# processes at once, SIGKILL during scripted edits. Label "cli".
add_test(NAME cli_library
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_library_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_library PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")
if(KEYPOSE_SANITIZE)
  # `thumbnails --library` renders with Mesa llvmpipe, whose allocations LeakSanitizer cannot
  # trace (as in tests/gl); ASan and UBSan stay on, and keypose_library_tests keep leak checks.
  set_property(TEST cli_library APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# Concurrent use of one library (issue 14): two list loops, two edit --script writers on one
# clip, and a soak of readers, writers, an index and truth imports for KEYPOSE_SOAK_SECONDS
# (default 60 under CI=true, 20 otherwise); nothing set aside, no acknowledged edit lost.
add_test(NAME cli_library_concurrency
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_library_concurrency_cli.py
    $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_library_concurrency PROPERTIES LABELS cli TIMEOUT 420
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")

# Curating from the command line (issue 17): tag (rating, label, tags), list --tag/--rating-min/
# --label against the set tagged, two tag processes on one clip, bad arguments, a read-only
# library as an unprivileged user (setpriv). Label "cli".
add_test(NAME cli_library_tags
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_tag_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_library_tags PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")

# Hostile folders and names (issue 14): odd names, FIFOs, SIGTERM during index, retried failures,
# identical files renamed together, symlinks out of the library and in .keypose, another user's
# per-user folder, crafted rel_path rows, disk full. Every command under a timeout. Label "cli".
add_test(NAME cli_library_hostile
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_library_hostile.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_library_hostile PROPERTIES LABELS cli TIMEOUT 600
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")
if(KEYPOSE_SANITIZE)
  set_property(TEST cli_library_hostile APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# keypose-cli thumbnails (one clip, --library) with no display at all: DISPLAY is taken out of
# the child's environment, no Xvfb (issue 17). GUI builds only. Label "cli".
if(KEYPOSE_GUI)
  add_test(NAME cli_headless
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_headless_cli.py
      $<TARGET_FILE:keypose-cli>)
  set_tests_properties(cli_headless PROPERTIES LABELS cli TIMEOUT 300
    ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")
  if(KEYPOSE_SANITIZE)
    # Mesa llvmpipe's allocations, as for cli_library.
    set_property(TEST cli_headless APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
endif()

# `keypose --help` and `--version` with no display (issue 15). GUI builds only. Label "cli".
if(KEYPOSE_GUI)
  add_test(NAME cli_gui_help
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_gui_help.py
      $<TARGET_FILE:keypose>)
  set_tests_properties(cli_gui_help PROPERTIES LABELS cli TIMEOUT 60)
endif()

# keypose-cli eval end to end on the shared walks with tests/data/truth, scored a second way by
# the reference's fmeasure.py; also that script/derive-truth still derives the shipped truth.
add_test(NAME cli_eval
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_eval_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_eval PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR};KEYPOSE_REFERENCE_DIR=${KEYPOSE_REFERENCE_DIR}")

# script/sweep-presets's coordinate search and leave-one-out folds on a hand-worked case (three
# clips, two scored settings: which one each fold picks). No data, no keypose-cli. Label "cli".
add_test(NAME script_sweep_presets
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_sweep_presets.py)
set_tests_properties(script_sweep_presets PROPERTIES LABELS cli TIMEOUT 60)

# keypose-cli export (issue 16; docs/formats.md "Export"): every shared walk (BVH, ASF/AMC) and
# a glTF clip as BVH, --keyframes / --hold / --range, read back by the reference's reader (its FK
# of the original; between keyposes scipy's slerp); bad ranges, the input as output, an
# unwritable folder as uid 65534. Label "cli".
add_test(NAME cli_export
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_export_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_export PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR};KEYPOSE_REFERENCE_DIR=${KEYPOSE_REFERENCE_DIR}")
# The same exports imported by Blender (headless, ~2 s a clip): joint positions at the keyposes
# within 1e-4 body heights of the original's. Labels "cli;blender" (ctest -L blender); Blender
# missing fails under CI=true (exit 77 = skipped elsewhere).
add_test(NAME cli_export_blender
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_export_cli.py $<TARGET_FILE:keypose-cli> --blender)
set_tests_properties(cli_export_blender PROPERTIES LABELS "cli;blender" TIMEOUT 600
  SKIP_RETURN_CODE 77
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR};KEYPOSE_REFERENCE_DIR=${KEYPOSE_REFERENCE_DIR}")

# keypose-cli align (issue 19): real walks two and three at once against analyze's keyposes, a
# clip against itself, bad input (one clip, no human roles, an unwritable --json as uid 65534);
# with the GUI, thumbnails --align's sheet cell by cell. Label "cli".
add_test(NAME cli_align
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_align_cli.py $<TARGET_FILE:keypose-cli>
    --gui $<IF:$<BOOL:${KEYPOSE_GUI}>,ON,OFF>)
set_tests_properties(cli_align PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")

# keypose-cli on C3D marker files (issue 16): analyze the shared samples, Plug-in Gait roles,
# a broken copy refused with its byte offset, index/list with format "c3d". Label "cli".
add_test(NAME cli_c3d
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_c3d_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_c3d PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")

# FBX end to end: analyze the shared animated files (frames, rate, a take by name), a truncated
# copy refused with its byte offset, index/list with format "fbx". Label "cli".
add_test(NAME cli_fbx
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_fbx_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_fbx PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")

# keypose-cli demo-library end to end, and eval on the generated library (issue 21). Label "cli".
add_test(NAME cli_demo_library
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_demo_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_demo_library PROPERTIES LABELS cli TIMEOUT 300)

# keypose-cli compare end to end on the shared walks: every cell against eval --method M --preset
# walk, category means, missing truth, the paper-count line, --plot (with the GUI). Label "cli".
add_test(NAME cli_compare
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_compare_cli.py
    $<TARGET_FILE:keypose-cli> --gui $<IF:$<BOOL:${KEYPOSE_GUI}>,ON,OFF>)
set_tests_properties(cli_compare PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")
if(KEYPOSE_SANITIZE)
  # --plot starts Qt (offscreen platform, fontconfig), whose allocations LeakSanitizer cannot
  # trace (as for cli_library); ASan and UBSan stay on.
  set_property(TEST cli_compare APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# keypose-cli eval --reconstruction and compare's reconstruction column on real clips (issue 18).
# Label "cli".
add_test(NAME cli_reconstruction
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_reconstruction_cli.py
    $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_reconstruction PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")

# keypose-cli edit --script: quoted clip names, comments, errors with line:column. Label "cli".
add_test(NAME cli_edit_script
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_edit_script_cli.py $<TARGET_FILE:keypose-cli>)
set_tests_properties(cli_edit_script PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "KEYPOSE_MOCAP_DIR=${KEYPOSE_MOCAP_DIR}")
