find_package(GTest REQUIRED)
include(GoogleTest)

# Core tests: GoogleTest, no Qt. Label "core".
add_executable(keypose_core_tests
  core/test_main.cpp
)
target_link_libraries(keypose_core_tests PRIVATE keypose_core GTest::gtest)
target_compile_definitions(keypose_core_tests PRIVATE
  KEYPOSE_DEFAULT_MOCAP_DIR="${KEYPOSE_MOCAP_DIR}"
  KEYPOSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(keypose_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

if(KEYPOSE_FUZZ)
  add_subdirectory(fuzz)
endif()
