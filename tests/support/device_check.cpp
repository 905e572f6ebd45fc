// pvn3d_device_check: opens the device the tests would use (tests/support/device_test.h: the
// same options, PVN3D_DEVICE, PVN3D_VALIDATION) and prints its line; exits 1 with the reason when
// it cannot. ctest runs it first, as the fixture every conformance and slow test requires, so a
// device that does not exist fails once and the cases are reported "not run", not failed one by
// one.
#include <cstdio>
#include <exception>

#include "tests/support/device_test.h"

int main() {
  try {
    pvn3d::test::context();  // prints "[device] ..."
  } catch (const std::exception& e) {
    std::fprintf(stderr, "device check: %s\n", e.what());
    return 1;
  }
  pvn3d::test::release_contexts();
  std::printf("device check: OK\n");
  return 0;
}
