include(GoogleTest)

add_library(pvn3d_test_support STATIC support/device_test.cpp support/compare.cpp)
target_link_libraries(pvn3d_test_support PUBLIC pvn3d_kernels GTest::gtest)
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
