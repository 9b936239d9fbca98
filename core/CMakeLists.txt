# keypose_core: the Qt-free library (formats, skeleton, kinematics, signal, keyposes, evaluation).
add_library(keypose_core STATIC
  model/error.cpp
  model/skeleton.cpp
  model/clip.cpp
)
target_include_directories(keypose_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(keypose_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(keypose_core PRIVATE $<$<CONFIG:Release>:-O3>)
