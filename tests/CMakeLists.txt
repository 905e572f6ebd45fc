include(GoogleTest)

add_library(pvn3d_test_support STATIC support/device_test.cpp support/compare.cpp)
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

# The tools, run as a user runs them, with validation on; a validation message fails the test.
set(validation_env "PVN3D_VALIDATION=1")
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
endif()
if(PVN3D_BUILD_BENCH)
  add_test(NAME bench.gemm_smoke COMMAND pvn3d-bench-ops gemm --m 17 --k 33 --n 101 --reps 1)
  set_tests_properties(bench.gemm_smoke PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "GFLOP/s"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|wrong")
  add_test(NAME bench.gemm_smoke_tiled COMMAND pvn3d-bench-ops gemm --m 17 --k 33 --n 101 --reps 1 --variant tiled)
  set_tests_properties(bench.gemm_smoke_tiled PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "GFLOP/s"
                       FAIL_REGULAR_EXPRESSION "${validation_fail}|wrong")
  # The pre- and post-processing benchmarks on small inputs (they check their results first).
  add_test(NAME bench.pose_mean_shift_smoke COMMAND pvn3d-bench-pose mean_shift --n 300 --groups 3 --reps 1)
  add_test(NAME bench.pose_post_smoke COMMAND pvn3d-bench-pose post --n 1500 --objects 2 --classes 4 --reps 1 --densest)
  add_test(NAME bench.pose_pre_smoke COMMAND pvn3d-bench-pose pre --height 48 --width 64 --n 512 --reps 1)
  set_tests_properties(bench.pose_mean_shift_smoke bench.pose_post_smoke bench.pose_pre_smoke
                       PROPERTIES LABELS unit ENVIRONMENT "${validation_env}"
                       PASS_REGULAR_EXPRESSION "check "
                       FAIL_REGULAR_EXPRESSION "${validation_fail}")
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
