# keypose_core: the Qt-free library (formats, skeleton, kinematics, signal, keyposes, evaluation).
add_library(keypose_core STATIC
  model/error.cpp
  model/skeleton.cpp
  model/clip.cpp
  model/demo_clip.cpp
  demo/demo_rig.cpp
  demo/demo_library.cpp
  formats/clip_writer.cpp
  kinematics/joint_roles.cpp
  kinematics/skeleton_structure.cpp
  kinematics/role_mapping_store.cpp
  kinematics/upright.cpp
  formats/text_reader.cpp
  formats/bvh.cpp
  formats/asf_amc.cpp
  formats/c3d.cpp
  formats/marker_clip.cpp
  formats/gltf.cpp
  formats/fbx.cpp
  formats/reader_registry.cpp
  formats/safe_open.cpp
  kinematics/batch_trig.cpp
  kinematics/block_kinematics.cpp
  kinematics/forward_kinematics.cpp
  kinematics/pose_features.cpp
  kinematics/pose_descriptor.cpp
  keypose/alignment.cpp
  keypose/params.cpp
  keypose/extractor.cpp
  keypose/lead_trim.cpp
  keypose/speed_stream.cpp
  keypose/scale_levels.cpp
  keypose/chains.cpp
  keypose/selection.cpp
  keypose/edits.cpp
  keypose/edit_script.cpp
  keypose/directional.cpp
  io/analysis_json.cpp
  io/clip_export.cpp
  evaluation/fmeasure.cpp
  evaluation/truth.cpp
  evaluation/curve_simplification.cpp
  evaluation/methods.cpp
  evaluation/presets.cpp
  evaluation/breakpoints.cpp
  evaluation/pose_curve.cpp
  evaluation/mutual_information.cpp
  evaluation/cm_ee.cpp
  evaluation/clustering.cpp
  evaluation/reconstruction.cpp
  signal/hp_filter.cpp
  signal/extrema.cpp
  signal/scales.cpp
  keypose/matching.cpp
  keypose/ward_mojena.cpp
  clipdata/clip_home.cpp
  clipdata/per_user.cpp
  clipdata/folder_home.cpp
  clipdata/demo_home.cpp
  clipdata/clip_pipeline.cpp
  clipdata/clip_alignment.cpp
)
target_include_directories(keypose_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(ZLIB REQUIRED)
# xxHash: the per-user annotation folder's names (clipdata/per_user, as library/ names its folders).
find_library(KEYPOSE_XXHASH_LIB xxhash REQUIRED)
target_link_libraries(keypose_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE ZLIB::ZLIB ${KEYPOSE_XXHASH_LIB})
target_compile_options(keypose_core PRIVATE $<$<CONFIG:Release>:-O3>)
# Vectorised sin/cos for the analysis' forward kinematics (kinematics/batch_trig.h): glibc declares
# libmvec's variants only under -ffast-math, and GCC vectorises that loop only at -O3. The unit
# holds one multiply and the calls, so fast-math changes nothing else there.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(kinematics/batch_trig.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffast-math")
  find_library(KEYPOSE_MVEC_LIB mvec REQUIRED)
  target_link_libraries(keypose_core PRIVATE ${KEYPOSE_MVEC_LIB})
endif()

# keypose_library: the library index (docs/library.md) — SQLite (C API) and xxHash, no Qt.
find_package(SQLite3 REQUIRED)
add_library(keypose_library STATIC
  library/sqlite_schema.cpp
  library/sqlite_store.cpp
  library/sqlite_store_user.cpp
  library/sqlite_store_cache.cpp
  library/analysis_codec.cpp
  library/location.cpp
  library/scanner.cpp
  library/library_state.cpp
  library/indexer.cpp
  library/pose_index.cpp
  library/library_parts.cpp
  library/library.cpp
  library/curation.cpp
  library/library_home.cpp
  library/pg_store.cpp
  library/pg_store_user.cpp
)
# The team library's server backend (issue 20): libpq (Debian libpq-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
target_link_libraries(keypose_library PUBLIC keypose_core PRIVATE SQLite::SQLite3 ${KEYPOSE_XXHASH_LIB}
  PkgConfig::LIBPQ)
target_compile_options(keypose_library PRIVATE $<$<CONFIG:Release>:-O3>)
