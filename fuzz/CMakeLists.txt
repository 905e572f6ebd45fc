# libFuzzer targets (scripts/fuzz.sh builds and runs them from fuzz/corpus/<target>/).
function(pvn3d_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pvn3d_internal)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  pvn3d_warnings(${name})
endfunction()

pvn3d_fuzzer(fuzz_model_file model_file_fuzz.cpp)

add_executable(make_model_seeds make_model_seeds.cpp)
target_link_libraries(make_model_seeds PRIVATE pvn3d_internal)
pvn3d_warnings(make_model_seeds)
pvn3d_fuzzer(fuzz_camera_json camera_json_fuzz.cpp)
pvn3d_fuzzer(fuzz_bop_scene bop_scene_fuzz.cpp)
pvn3d_fuzzer(fuzz_models_info models_info_fuzz.cpp)
pvn3d_fuzzer(fuzz_image image_fuzz.cpp)
