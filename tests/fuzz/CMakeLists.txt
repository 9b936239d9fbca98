# libFuzzer harnesses for the format readers (KEYPOSE_FUZZ=ON, clang only). The top-level
# CMakeLists compiles everything with -fsanitize=fuzzer-no-link,address,undefined; the harnesses
# add libFuzzer's main at link time. Run them with tests/fuzz/run_fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "KEYPOSE_FUZZ needs clang (CXX=clang++); fuzz harnesses not built")
  return()
endif()

foreach(harness fuzz_bvh fuzz_asf_amc fuzz_truth fuzz_edits fuzz_role_mappings fuzz_edit_script
    fuzz_analyze fuzz_c3d fuzz_gltf fuzz_fbx)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE keypose_core keypose_fuzz_targets)
  target_compile_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
