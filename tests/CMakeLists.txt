include(GoogleTest)

add_library(pvn3d_test_support STATIC support/device_test.cpp support/compare.cpp
            support/rgb_reference.cpp
            support/point_reference.cpp support/golden.cpp
            support/network_golden.cpp)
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

# The tools, run as a user runs them, with validation on; a validation message fails the test.
set(validation_env "PVN3D_VALIDATION=1")
if(PVN3D_SANITIZE MATCHES "address")
  # The CLI and bench processes that run the whole pipeline on lavapipe end with LeakSanitizer
  # reports that are all "indirect" and all allocated inside libLLVM (lavapipe's JIT) or in an
  # "<unknown module>": the driver, dlclosed by the loader at vkDestroyInstance, takes the roots
  # of LLVM's global state with it, and no suppression can name an unloaded module. The same
  # code runs leak-checked in the gtest binaries (estimator, shipped model, 1000-frame soak),
  # so these process-level tests keep ASan and UBSan but not the leak check.
  list(APPEND validation_env "ASAN_OPTIONS=detect_leaks=0")
endif()
set(validation_fail "validation (error|warning)")
if(PVN3D_BUILD_CLI)
  add_test(NAME cli.selfcheck COMMAND pvn3d_cli selfcheck)
  set_tests_properties(cli.selfcheck PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "selfcheck PASSED"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}")
  add_test(NAME cli.devices COMMAND pvn3d_cli devices)
  set_tests_properties(cli.devices PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "\\* [0-9]+: .*storage range"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}")
  # No driver at all: the message names the package that fixes it.
  add_test(NAME cli.devices_without_driver COMMAND pvn3d_cli devices)
  set_tests_properties(cli.devices_without_driver PROPERTIES LABELS unit
                       ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json"
                       PASS_REGULAR_EXPRESSION "mesa-vulkan-drivers")
  add_test(NAME cli.unknown_device COMMAND pvn3d_cli selfcheck)
  set_tests_properties(cli.unknown_device PROPERTIES LABELS unit
                       ENVIRONMENT "PVN3D_DEVICE=no-such-gpu"
                       PASS_REGULAR_EXPRESSION "PVN3D_DEVICE='no-such-gpu' matches no Vulkan device")

  # The evaluation commands as a user runs them, on a small generated BOP dataset: the ground
  # truth fed back as predictions must score 100 in every column.
  set(mini "${CMAKE_CURRENT_BINARY_DIR}/cli_mini_dataset")
  add_test(NAME cli.synth_mini COMMAND pvn3d_cli synth --out ${mini} --frames 4
           --frames-per-scene 2 --width 128 --height 96 --seed 3 --threads 2 --overwrite)
  set_tests_properties(cli.synth_mini PROPERTIES LABELS unit FIXTURES_SETUP mini_dataset
                       PASS_REGULAR_EXPRESSION "wrote 4 frames in 2 scene")
  add_test(NAME cli.eval_gt COMMAND pvn3d_cli eval --dataset ${mini} --predictor gt
           --out ${mini}/results.json)
  set_tests_properties(cli.eval_gt PROPERTIES LABELS unit FIXTURES_REQUIRED mini_dataset
                       PASS_REGULAR_EXPRESSION "\nALL +[1-9][0-9]* +100.00 +100.00 +100.00 +100.00 +100.00 +100.00 +100.00\n")
  add_test(NAME cli.eval_model_missing COMMAND pvn3d_cli eval --dataset ${mini}
           --model missing.pvn3d)
  set_tests_properties(cli.eval_model_missing PROPERTIES LABELS unit
                       FIXTURES_REQUIRED mini_dataset
                       PASS_REGULAR_EXPRESSION "missing.pvn3d: cannot open")
  # The estimator behind `eval --model`, with a tiny random-weight model at the dataset's size:
  # the scores mean nothing, the evaluation of real predictions runs end to end.
  add_test(NAME cli.eval_random_model
           COMMAND sh -c "$<TARGET_FILE:pvn3d_cli> make-random-model --classes 6 --size 128x96 --out ${mini}/random.pvn3d && $<TARGET_FILE:pvn3d_cli> eval --dataset ${mini} --model ${mini}/random.pvn3d --out ${mini}/random_results.json")
  set_tests_properties(cli.eval_random_model PROPERTIES LABELS unit FIXTURES_REQUIRED mini_dataset
                       ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "\nALL +[1-9]"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}")
  # The shipped model on the shipped scene with ICP, as scripts/example.sh runs it without:
  # every object matched (5 instances), the confusion report printed.
  add_test(NAME cli.eval_shipped_model_icp
           COMMAND pvn3d_cli eval --dataset ${PROJECT_SOURCE_DIR}/models/sample_scene
                   --model ${PROJECT_SOURCE_DIR}/models/compact.pvn3d --icp
                   --out ${CMAKE_CURRENT_BINARY_DIR}/shipped_icp.json)
  set_tests_properties(cli.eval_shipped_model_icp PROPERTIES LABELS unit
                       ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "\nALL +5 .*confusions .*: none"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}")
  # A JPEG colour image (baseline and progressive, PIL-encoded from the sample scene): the
  # Huffman-table guard of host/io/image_io.cpp must let real JPEGs through.
  foreach(kind IN ITEMS "" "_progressive")
    add_test(NAME cli.estimate_jpeg_rgb${kind}
             COMMAND pvn3d_cli estimate --model ${PROJECT_SOURCE_DIR}/models/compact.pvn3d
                     --rgb ${CMAKE_CURRENT_SOURCE_DIR}/data/jpeg/sample_scene_rgb${kind}.jpg
                     --depth ${PROJECT_SOURCE_DIR}/models/sample_scene/test/000000/depth/000000.png
                     --camera ${PROJECT_SOURCE_DIR}/models/sample_scene/camera.json
                     --out ${CMAKE_CURRENT_BINARY_DIR}/jpeg${kind}_poses.json)
    set_tests_properties(cli.estimate_jpeg_rgb${kind} PROPERTIES LABELS unit
                         PASS_REGULAR_EXPRESSION "box .*can .*mug .*clamp .*clamp_xl")
  endforeach()
  add_test(NAME cli.eval_icp_needs_model COMMAND pvn3d_cli eval --dataset ${mini} --predictor gt --icp)
  set_tests_properties(cli.eval_icp_needs_model PROPERTIES LABELS unit FIXTURES_REQUIRED mini_dataset
                       PASS_REGULAR_EXPRESSION "--icp needs --model")
  # The box is 100 x 60 x 150 mm: radius = half the diagonal = 0.095 m, diameter 0.19 m.
  add_test(NAME cli.object_info COMMAND pvn3d_cli object-info ${mini}/models/obj_000001.ply)
  set_tests_properties(cli.object_info PROPERTIES LABELS unit FIXTURES_REQUIRED mini_dataset
                       PASS_REGULAR_EXPRESSION "\"radius\": 0\\.09(5|49999)")
  add_test(NAME cli.synth_unknown_option COMMAND pvn3d_cli synth --out ${mini}/x --framez 3)
  set_tests_properties(cli.synth_unknown_option PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "synth: unknown option '--framez'")
endif()
if(PVN3D_BUILD_BENCH)
  add_test(NAME bench.gemm_smoke COMMAND pvn3d-bench-ops gemm --m 17 --k 33 --n 101 --reps 1)
  set_tests_properties(bench.gemm_smoke PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "GFLOP/s"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|wrong")
  add_test(NAME bench.conv2d_smoke COMMAND pvn3d-bench-ops conv2d --cin 5 --cout 9 --h 11 --w 13 --reps 1)
  set_tests_properties(bench.conv2d_smoke PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "GFLOP/s"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|wrong")
  add_test(NAME bench.conv2d_smoke_direct COMMAND pvn3d-bench-ops conv2d --cin 5 --cout 9 --h 11 --w 13 --k 7 --stride 2 --pad 3 --algorithm direct --reps 1)
  set_tests_properties(bench.conv2d_smoke_direct PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "GFLOP/s"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|wrong")
  add_test(NAME bench.rgb_smoke COMMAND pvn3d-bench-rgb --config tiny --reps 1)
  set_tests_properties(bench.rgb_smoke PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "effective GFLOP/s"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|NaN")
  add_test(NAME bench.gemm_smoke_tiled COMMAND pvn3d-bench-ops gemm --m 17 --k 33 --n 101 --reps 1 --variant tiled)
  set_tests_properties(bench.gemm_smoke_tiled PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "GFLOP/s"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|wrong")
  # pvn3d-bench end to end (issue 8): tiny configuration, 3 frames, the JSON report written.
  add_test(NAME bench.network_smoke
           COMMAND sh -c "$<TARGET_FILE:pvn3d-bench> --config tiny --frames 3 --warmup 1 --json ${CMAKE_CURRENT_BINARY_DIR}/bench_smoke.json && grep -q '\"fps_median\"' ${CMAKE_CURRENT_BINARY_DIR}/bench_smoke.json && echo json-ok")
  set_tests_properties(bench.network_smoke PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "FPS +[0-9.]+ \\(median [0-9.]+ ms per frame.*over 3 frames.*top 15 of [0-9]+ nodes.*GFLOP/s.*json-ok"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|nan|inf ms")
  # The pre- and post-processing benchmarks on small inputs (they check their results first).
  add_test(NAME bench.pose_mean_shift_smoke COMMAND pvn3d-bench-pose mean_shift --n 300 --groups 3 --reps 1)
  add_test(NAME bench.pose_post_smoke COMMAND pvn3d-bench-pose post --n 1500 --objects 2 --classes 4 --reps 1 --densest)
  add_test(NAME bench.pose_pre_smoke COMMAND pvn3d-bench-pose pre --height 48 --width 64 --n 512 --reps 1)
  set_tests_properties(bench.pose_mean_shift_smoke bench.pose_post_smoke bench.pose_pre_smoke
                       PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "check "
                       FAIL_REGULAR_EXPRESSION "${validation_fail}")
endif()
if(PVN3D_BUILD_BENCH)
  # pvn3d-bench-points, every mode on small shapes: results checked against the CPU references.
  set(points_smoke
      "fps_loop\;fps --n 1000 --npoint 100 --reps 1"
      "fps_step\;fps --n 1000 --npoint 50 --variant step --reps 1"
      "ball_query\;ball_query --n 1000 --npoint 100 --reps 1"
      "ball_query_invocation\;ball_query --n 1000 --npoint 100 --reps 1 --ball-variant invocation --separate"
      "scaling\;scaling --ns 500,1000 --npoint 64 --reps 1"
      "heads\;heads --n 256 --config tiny --reps 1"
      "heads_broadcast\;heads --n 256 --config tiny --global broadcast --reps 1"
      "branch\;branch --n 512 --config tiny --reps 1")
  foreach(entry IN LISTS points_smoke)
    list(GET entry 0 mode)
    list(GET entry 1 args)
    separate_arguments(args)
    add_test(NAME bench.points_${mode}_smoke COMMAND pvn3d-bench-points ${args})
    set_tests_properties(bench.points_${mode}_smoke PROPERTIES LABELS unit
                         ENVIRONMENT "${validation_env}" PASS_REGULAR_EXPRESSION "check "
                         FAIL_REGULAR_EXPRESSION "${validation_fail}|differ|wrong|non-finite")
  endforeach()
endif()

if(PVN3D_BUILD_CLI)
  # A random tiny model written and read back by the CLI.
  add_test(NAME cli.model_info
           COMMAND sh -c "$<TARGET_FILE:pvn3d_cli> make-random-model --config tiny --out ${CMAKE_CURRENT_BINARY_DIR}/cli_tiny.pvn3d && $<TARGET_FILE:pvn3d_cli> info ${CMAKE_CURRENT_BINARY_DIR}/cli_tiny.pvn3d")
  set_tests_properties(cli.model_info PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "config +tiny: image 48 x 64, 512 points")
  add_test(NAME cli.info_missing_file COMMAND pvn3d_cli info /nonexistent/model.pvn3d)
  set_tests_properties(cli.info_missing_file PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "/nonexistent/model.pvn3d: cannot open")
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

if(PVN3D_BUILD_CLI)
  # `pvn3d estimate` end to end on the committed frame with a tiny random-weight model.
  add_test(NAME cli.estimate_tiny_frame
           COMMAND sh -c "$<TARGET_FILE:pvn3d_cli> make-random-model --config tiny --classes 6 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_estimate.pvn3d && $<TARGET_FILE:pvn3d_cli> estimate --model ${CMAKE_CURRENT_BINARY_DIR}/cli_estimate.pvn3d --rgb ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/rgb.png --depth ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/depth.png --camera ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/camera.json --out ${CMAKE_CURRENT_BINARY_DIR}/cli_poses.json --overlay ${CMAKE_CURRENT_BINARY_DIR}/cli_overlay.png")
  set_tests_properties(cli.estimate_tiny_frame PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "frame +2831 valid depth points.*wrote .*cli_poses.json.*wrote .*cli_overlay.png"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}")
  # The depth image must be 16-bit: an 8-bit PNG (here the RGB image) is refused by name.
  add_test(NAME cli.estimate_8bit_depth
           COMMAND pvn3d_cli estimate --model /nonexistent.pvn3d --rgb ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/rgb.png
                   --depth ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/rgb.png --camera ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/camera.json)
  set_tests_properties(cli.estimate_8bit_depth PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "rgb.png.*16-bit")
  add_test(NAME cli.estimate_missing_file
           COMMAND pvn3d_cli estimate --model /nonexistent.pvn3d --rgb /nonexistent/rgb.png
                   --depth /nonexistent/depth.png --camera /nonexistent/camera.json)
  set_tests_properties(cli.estimate_missing_file PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "/nonexistent/rgb.png")
endif()

if(PVN3D_BUILD_CLI)
  # No Vulkan loader at all (PVN3D_VULKAN_LOADER points at a file that does not exist): the message
  # names the packages that fix it.
  add_test(NAME cli.devices_without_loader COMMAND pvn3d_cli devices)
  set_tests_properties(cli.devices_without_loader PROPERTIES LABELS unit
                       ENVIRONMENT "PVN3D_VULKAN_LOADER=/nonexistent/libvulkan.so.1"
                       PASS_REGULAR_EXPRESSION "no Vulkan loader: could not open /nonexistent/libvulkan.so.1.*libvulkan1 and mesa-vulkan-drivers")
endif()

if(PVN3D_BUILD_CLI)
  # A camera file made for another image size is refused, naming both sizes.
  add_test(NAME cli.estimate_camera_size_mismatch
           COMMAND sh -c "printf '{\"fx\": 100, \"fy\": 100, \"cx\": 64, \"cy\": 48, \"depth_scale\": 0.1, \"width\": 128, \"height\": 96}' > ${CMAKE_CURRENT_BINARY_DIR}/camera_128x96.json && $<TARGET_FILE:pvn3d_cli> estimate --model /nonexistent.pvn3d --rgb ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/rgb.png --depth ${CMAKE_CURRENT_SOURCE_DIR}/data/frame_tiny/depth.png --camera ${CMAKE_CURRENT_BINARY_DIR}/camera_128x96.json")
  set_tests_properties(cli.estimate_camera_size_mismatch PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "camera file is for 128 x 96 images, the RGB image is 64 x 48")
  # Validation asked for but the layer missing (VK_LAYER_PATH hides it): the package is named.
  add_test(NAME cli.validation_layer_missing COMMAND pvn3d_cli selfcheck)
  set_tests_properties(cli.validation_layer_missing PROPERTIES LABELS unit
                       ENVIRONMENT "PVN3D_VALIDATION=1;VK_LAYER_PATH=/nonexistent"
                       PASS_REGULAR_EXPRESSION "VK_LAYER_KHRONOS_validation is not installed: install vulkan-validationlayers")
endif()
