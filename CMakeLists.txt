cmake_minimum_required(VERSION 3.25)
project(keypose VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KEYPOSE_GUI "Build the Qt application and the ui library" ON)
option(KEYPOSE_TESTS "Build the tests" ON)
option(KEYPOSE_BENCH "Build the benchmarks" ON)
option(KEYPOSE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(KEYPOSE_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)

if(KEYPOSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(KEYPOSE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)  # GCC 12 false positives in std::string concatenation
endif()

# ccache when present: worktrees and the two CI builds share compiled objects.
find_program(KEYPOSE_CCACHE ccache)
if(KEYPOSE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${KEYPOSE_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# Where the real clips live; tests read KEYPOSE_MOCAP_DIR at run time, defaulting to this.
set(KEYPOSE_MOCAP_DIR "${CMAKE_SOURCE_DIR}/../shared/mocap" CACHE PATH "Shared mocap clips")
set(KEYPOSE_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/../shared/reference" CACHE PATH "Reference implementation")

add_subdirectory(core)
if(KEYPOSE_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(KEYPOSE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KEYPOSE_BENCH AND NOT KEYPOSE_SANITIZE AND NOT KEYPOSE_FUZZ)
  add_subdirectory(bench)
endif()
