include(GoogleTest)

add_library(pvn3d_test_support STATIC support/device_test.cpp support/compare.cpp
            support/rgb_reference.cpp
            support/point_reference.cpp support/golden.cpp
            support/network_golden.cpp support/real_depth_scene.cpp
            support/knn_reference.cpp)
target_link_libraries(pvn3d_test_support PUBLIC pvn3d GTest::gtest)
pvn3d_warnings(pvn3d_test_support)

# One binary per label; every test runs in its own process (gtest_discover_tests), on the device
# pvn3d would choose (lavapipe in CI), with the validation layer on (tests/support).
function(pvn3d_test_binary target label)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE pvn3d_test_support GTest::gtest_main)
  pvn3d_warnings(${target})
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS ${label}
                       DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB unit_sources CONFIGURE_DEPENDS unit/*.cpp runtime/*.cpp)
pvn3d_test_binary(pvn3d_unit_tests unit ${unit_sources})
file(GLOB conformance_sources CONFIGURE_DEPENDS conformance/*.cpp)
pvn3d_test_binary(pvn3d_conformance_tests conformance ${conformance_sources})
file(GLOB slow_sources CONFIGURE_DEPENDS slow/*.cpp)
pvn3d_test_binary(pvn3d_slow_tests slow ${slow_sources})
# Golden data made at test time (tests/golden/*.sh make it and run this binary, which is not
# discovered: without the data its one test has nothing to compare).
add_executable(pvn3d_golden_network_test golden/golden_network_test.cpp)
target_link_libraries(pvn3d_golden_network_test PRIVATE pvn3d_test_support GTest::gtest_main)
pvn3d_warnings(pvn3d_golden_network_test)
add_test(NAME slow.network_full_vs_pytorch
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/network_full_size.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR} $<TARGET_FILE:pvn3d_golden_network_test>)
add_test(NAME tools.checkpoint_to_device
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/checkpoint_to_device.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR} $<TARGET_FILE:pvn3d_golden_network_test>)
set_tests_properties(tools.checkpoint_to_device PROPERTIES LABELS unit TIMEOUT 600
                     PASS_REGULAR_EXPRESSION "PASSED"
                     FAIL_REGULAR_EXPRESSION "FAILED|validation (error|warning)")
set_tests_properties(slow.network_full_vs_pytorch PROPERTIES LABELS slow TIMEOUT 1800)

# --- process tests: the tools run as a user runs them ---------------------------------------------
# pvn3d_process_test(<name> EXIT <0|nonzero|N> EXPECT <regex> [ENV <k=v>...] [NO_VALIDATION]
#                    [SETUP <fixture>] [REQUIRES <fixture>] [TIMEOUT <s>] COMMAND <command...>)
# One row per test. Every test runs in label unit with the validation layer on (NO_VALIDATION for
# the tests about a missing layer or driver), must print EXPECT and exit as EXIT says
# (tests/support/run_process_test.sh), and fails on any validation message or sanitizer report.
set(process_test_runner "${CMAKE_CURRENT_SOURCE_DIR}/support/run_process_test.sh")
set(process_test_fail
    "validation (error|warning)|LeakSanitizer|AddressSanitizer|runtime error:|run_process_test: unexpected exit status")
function(pvn3d_process_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "NO_VALIDATION" "EXIT;EXPECT;SETUP;REQUIRES;TIMEOUT"
                        "ENV;COMMAND")
  if(NOT DEFINED T_EXIT OR NOT DEFINED T_EXPECT OR NOT T_COMMAND)
    message(FATAL_ERROR "pvn3d_process_test(${name}): EXIT, EXPECT and COMMAND are required")
  endif()
  add_test(NAME ${name} COMMAND ${process_test_runner} ${T_EXIT} ${T_COMMAND})
  set(env ${T_ENV})
  if(NOT T_NO_VALIDATION)
    list(PREPEND env "PVN3D_VALIDATION=1")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "${T_EXPECT}"
                       FAIL_REGULAR_EXPRESSION "${process_test_fail}")
  if(env)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}")
  endif()
  if(T_SETUP)
    set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${T_SETUP})
  endif()
  if(T_REQUIRES)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED ${T_REQUIRES})
  endif()
  if(T_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

set(data "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(out "${CMAKE_CURRENT_BINARY_DIR}")
# One string, for the `sh -c` command lines.
set(tiny_frame "--rgb ${data}/frame_tiny/rgb.png --depth ${data}/frame_tiny/depth.png --camera ${data}/frame_tiny/camera.json")
set(shipped_model "${PROJECT_SOURCE_DIR}/models/compact.pvn3d")
set(sample_scene "${PROJECT_SOURCE_DIR}/models/sample_scene")
set(mini "${out}/cli_mini_dataset")

if(PVN3D_BUILD_CLI)
  set(cli $<TARGET_FILE:pvn3d_cli>)
  # Devices and the self-check; no loader, no driver, no layer, an unknown device: the message
  # names what fixes it.
  pvn3d_process_test(cli.selfcheck EXIT 0 EXPECT "selfcheck PASSED" COMMAND ${cli} selfcheck)
  pvn3d_process_test(cli.devices EXIT 0 EXPECT "\\* [0-9]+: .*storage range"
                     COMMAND ${cli} devices)
  pvn3d_process_test(cli.devices_without_driver EXIT nonzero EXPECT "mesa-vulkan-drivers"
                     NO_VALIDATION
                     ENV "VK_ICD_FILENAMES=/nonexistent/icd.json" "VK_DRIVER_FILES=/nonexistent/icd.json"
                     COMMAND ${cli} devices)
  pvn3d_process_test(cli.devices_without_loader EXIT nonzero NO_VALIDATION
                     EXPECT "no Vulkan loader: could not open /nonexistent/libvulkan.so.1.*libvulkan1 and mesa-vulkan-drivers"
                     ENV "PVN3D_VULKAN_LOADER=/nonexistent/libvulkan.so.1"
                     COMMAND ${cli} devices)
  pvn3d_process_test(cli.unknown_device EXIT nonzero
                     EXPECT "PVN3D_DEVICE='no-such-gpu' matches no Vulkan device"
                     ENV "PVN3D_DEVICE=no-such-gpu" COMMAND ${cli} selfcheck)
  pvn3d_process_test(cli.validation_layer_missing EXIT nonzero NO_VALIDATION
                     EXPECT "VK_LAYER_KHRONOS_validation is not installed: install vulkan-validationlayers"
                     ENV "PVN3D_VALIDATION=1" "VK_LAYER_PATH=/nonexistent" COMMAND ${cli} selfcheck)

  # Model files written and read back.
  pvn3d_process_test(cli.model_info EXIT 0 EXPECT "config +tiny: image 48 x 64, 512 points"
                     COMMAND sh -c "${cli} make-random-model --config tiny --out ${out}/cli_tiny.pvn3d && ${cli} info ${out}/cli_tiny.pvn3d")
  pvn3d_process_test(cli.info_missing_file EXIT nonzero
                     EXPECT "/nonexistent/model.pvn3d: cannot open"
                     COMMAND ${cli} info /nonexistent/model.pvn3d)

  # `pvn3d estimate` end to end on the committed frame with a tiny random-weight model.
  pvn3d_process_test(cli.estimate_tiny_frame EXIT 0
                     EXPECT "frame +2831 valid depth points.*wrote .*cli_poses.json.*wrote .*cli_overlay.png"
                     COMMAND sh -c "${cli} make-random-model --config tiny --classes 6 --out ${out}/cli_estimate.pvn3d && ${cli} estimate --model ${out}/cli_estimate.pvn3d ${tiny_frame} --out ${out}/cli_poses.json --overlay ${out}/cli_overlay.png")
  # A JPEG colour image (baseline and progressive, PIL-encoded from the sample scene) with the
  # shipped model: the Huffman-table guard of host/io/image_io.cpp must let real JPEGs through,
  # and every object of the scene is found.
  foreach(kind IN ITEMS "" "_progressive")
    pvn3d_process_test(cli.estimate_jpeg_rgb${kind} EXIT 0
                       EXPECT "box .*can .*mug .*clamp .*clamp_xl"
                       COMMAND ${cli} estimate --model ${shipped_model}
                               --rgb ${data}/jpeg/sample_scene_rgb${kind}.jpg
                               --depth ${sample_scene}/test/000000/depth/000000.png
                               --camera ${sample_scene}/camera.json
                               --out ${out}/jpeg${kind}_poses.json)
  endforeach()
  # Bad inputs of estimate, each refused by name before any work.
  pvn3d_process_test(cli.estimate_8bit_depth EXIT nonzero EXPECT "rgb.png.*16-bit"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb ${data}/frame_tiny/rgb.png
                             --depth ${data}/frame_tiny/rgb.png --camera ${data}/frame_tiny/camera.json)
  pvn3d_process_test(cli.estimate_missing_file EXIT nonzero EXPECT "/nonexistent/rgb.png"
                     COMMAND ${cli} estimate --model /nonexistent.pvn3d --rgb /nonexistent/rgb.png
                             --depth /nonexistent/depth.png --camera /nonexistent/camera.json)
  pvn3d_process_test(cli.estimate_camera_size_mismatch EXIT nonzero
                     EXPECT "camera file is for 128 x 96 images, the RGB image is 64 x 48"
                     COMMAND sh -c "printf '{\"fx\": 100, \"fy\": 100, \"cx\": 64, \"cy\": 48, \"depth_scale\": 0.1, \"width\": 128, \"height\": 96}' > ${out}/camera_128x96.json && ${cli} estimate --model /nonexistent.pvn3d --rgb ${data}/frame_tiny/rgb.png --depth ${data}/frame_tiny/depth.png --camera ${out}/camera_128x96.json")

  # Evaluation on a small generated BOP dataset: the ground truth fed back as predictions must
  # score 100 in every column; a tiny random-weight model at the dataset's size runs the
  # evaluation of real predictions end to end (its scores mean nothing).
  pvn3d_process_test(cli.synth_mini EXIT 0 SETUP mini_dataset EXPECT "wrote 4 frames in 2 scene"
                     COMMAND ${cli} synth --out ${mini} --frames 4 --frames-per-scene 2 --width 128
                             --height 96 --seed 3 --threads 2 --overwrite)
  pvn3d_process_test(cli.eval_gt EXIT 0 REQUIRES mini_dataset
                     EXPECT "\nALL +[1-9][0-9]* +100.00 +100.00 +100.00 +100.00 +100.00 +100.00 +100.00\n"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --out ${mini}/results.json)
  pvn3d_process_test(cli.eval_model_missing EXIT nonzero REQUIRES mini_dataset
                     EXPECT "missing.pvn3d: cannot open"
                     COMMAND ${cli} eval --dataset ${mini} --model missing.pvn3d)
  pvn3d_process_test(cli.eval_random_model EXIT 0 REQUIRES mini_dataset EXPECT "\nALL +[1-9]"
                     COMMAND sh -c "${cli} make-random-model --classes 6 --size 128x96 --out ${mini}/random.pvn3d && ${cli} eval --dataset ${mini} --model ${mini}/random.pvn3d --out ${mini}/random_results.json")
  pvn3d_process_test(cli.eval_icp_needs_model EXIT nonzero REQUIRES mini_dataset
                     EXPECT "--icp needs --model"
                     COMMAND ${cli} eval --dataset ${mini} --predictor gt --icp)
  # The shipped model on the shipped scene with ICP, as scripts/example.sh runs it without:
  # every object matched (5 instances), the confusion report printed.
  pvn3d_process_test(cli.eval_shipped_model_icp EXIT 0 EXPECT "\nALL +5 .*confusions .*: none"
                     COMMAND ${cli} eval --dataset ${sample_scene} --model ${shipped_model} --icp
                             --out ${out}/shipped_icp.json)
  # The box is 100 x 60 x 150 mm: radius = half the diagonal = 0.095 m, diameter 0.19 m.
  pvn3d_process_test(cli.object_info EXIT 0 REQUIRES mini_dataset
                     EXPECT "\"radius\": 0\\.09(5|49999)"
                     COMMAND ${cli} object-info ${mini}/models/obj_000001.ply)
  pvn3d_process_test(cli.synth_unknown_option EXIT nonzero
                     EXPECT "synth: unknown option '--framez'"
                     COMMAND ${cli} synth --out ${mini}/x --framez 3)
endif()

if(PVN3D_BUILD_BENCH)
  # Every bench tool on small shapes; each checks its results against the CPU references first.
  set(ops $<TARGET_FILE:pvn3d-bench-ops>)
  set(bench_wrong "wrong|differ|non-finite|NaN")
  set(bench_rows
      "gemm\;${ops} gemm --m 17 --k 33 --n 101 --reps 1\;GFLOP/s"
      "gemm_tiled\;${ops} gemm --m 17 --k 33 --n 101 --reps 1 --variant tiled\;GFLOP/s"
      "conv2d\;${ops} conv2d --cin 5 --cout 9 --h 11 --w 13 --reps 1\;GFLOP/s"
      "conv2d_direct\;${ops} conv2d --cin 5 --cout 9 --h 11 --w 13 --k 7 --stride 2 --pad 3 --algorithm direct --reps 1\;GFLOP/s"
      "rgb\;$<TARGET_FILE:pvn3d-bench-rgb> --config tiny --reps 1\;effective GFLOP/s"
      "pose_mean_shift\;$<TARGET_FILE:pvn3d-bench-pose> mean_shift --n 300 --groups 3 --reps 1\;check "
      "pose_post\;$<TARGET_FILE:pvn3d-bench-pose> post --n 1500 --objects 2 --classes 4 --reps 1 --densest\;check "
      "pose_pre\;$<TARGET_FILE:pvn3d-bench-pose> pre --height 48 --width 64 --n 512 --reps 1\;check ")
  foreach(row IN LISTS bench_rows)
    list(GET row 0 name)
    list(GET row 1 command)
    list(GET row 2 expect)
    separate_arguments(command)
    pvn3d_process_test(bench.${name}_smoke EXIT 0 EXPECT "${expect}" COMMAND ${command})
    set_property(TEST bench.${name}_smoke APPEND PROPERTY FAIL_REGULAR_EXPRESSION "${bench_wrong}")
  endforeach()
  set(points $<TARGET_FILE:pvn3d-bench-points>)
  set(points_rows
      "fps_loop\;fps --n 1000 --npoint 100 --reps 1"
      "fps_step\;fps --n 1000 --npoint 50 --variant step --reps 1"
      "ball_query\;ball_query --n 1000 --npoint 100 --reps 1"
      "ball_query_invocation\;ball_query --n 1000 --npoint 100 --reps 1 --ball-variant invocation --separate"
      "scaling\;scaling --ns 500,1000 --npoint 64 --reps 1"
      "heads\;heads --n 256 --config tiny --reps 1"
      "heads_broadcast\;heads --n 256 --config tiny --global broadcast --reps 1"
      "branch\;branch --n 512 --config tiny --reps 1")
  foreach(row IN LISTS points_rows)
    list(GET row 0 name)
    list(GET row 1 args)
    separate_arguments(args)
    pvn3d_process_test(bench.points_${name}_smoke EXIT 0 EXPECT "check " COMMAND ${points} ${args})
    set_property(TEST bench.points_${name}_smoke APPEND PROPERTY FAIL_REGULAR_EXPRESSION "${bench_wrong}")
  endforeach()
  # pvn3d-bench end to end: tiny configuration, 3 frames, the JSON report written.
  pvn3d_process_test(bench.network_smoke EXIT 0
                     EXPECT "FPS +[0-9.]+ \\(median [0-9.]+ ms per frame.*over 3 frames.*top 15 of [0-9]+ nodes.*GFLOP/s.*json-ok"
                     COMMAND sh -c "$<TARGET_FILE:pvn3d-bench> --config tiny --frames 3 --warmup 1 --json ${out}/bench_smoke.json && grep -q '\"fps_median\"' ${out}/bench_smoke.json && echo json-ok")
  set_property(TEST bench.network_smoke APPEND PROPERTY FAIL_REGULAR_EXPRESSION "nan|inf ms")
endif()

# The Python tools (tools/tests: reference model, point ops, converter, golden files) with Debian's
# python3-torch. pvn3d_config_dump gives them the C++ configurations and weight lists to match.
add_executable(pvn3d_config_dump tools/config_dump.cpp)
target_link_libraries(pvn3d_config_dump PRIVATE pvn3d)
pvn3d_warnings(pvn3d_config_dump)
# The device's point-sampling permutation, for tools/eval_reference.py.
add_executable(pvn3d_sample_order tools/sample_order.cpp)
target_link_libraries(pvn3d_sample_order PRIVATE pvn3d_kernels)
pvn3d_warnings(pvn3d_sample_order)
add_test(NAME tools.python
         COMMAND ${CMAKE_COMMAND} -E env PVN3D_CONFIG_DUMP=$<TARGET_FILE:pvn3d_config_dump>
                 /usr/bin/python3 -m unittest discover -s tools/tests -t tools
         WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
set_tests_properties(tools.python PROPERTIES LABELS unit TIMEOUT 600)

# The sanitizer stage's own check (scripts/test-sanitizers.sh): a leak of ours in a binary that
# uses the device must still be reported by LeakSanitizer and fail, now that the drivers stay
# mapped (runtime/driver_pinning.h); the same binary without the leak must pass clean.
if(PVN3D_SANITIZE MATCHES "address")
  add_executable(pvn3d_leak_probe support/leak_probe.cpp)
  target_link_libraries(pvn3d_leak_probe PRIVATE pvn3d_test_support)
  pvn3d_warnings(pvn3d_leak_probe)
  pvn3d_process_test(sanitizer.clean_device_run_passes EXIT 0 EXPECT "leak_probe: ran .* on "
                     COMMAND $<TARGET_FILE:pvn3d_leak_probe>)
  add_test(NAME sanitizer.own_leak_is_reported COMMAND $<TARGET_FILE:pvn3d_leak_probe> --leak)
  set_tests_properties(sanitizer.own_leak_is_reported PROPERTIES LABELS unit
                       ENVIRONMENT "PVN3D_VALIDATION=1"
                       PASS_REGULAR_EXPRESSION "Direct leak of 4096 byte.*leak_on_purpose"
                       FAIL_REGULAR_EXPRESSION "validation (error|warning)")
endif()
