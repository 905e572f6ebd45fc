// DeviceInfo's reading of the driver: Mesa's release from driverInfo, and the loop budget the
// data-dependent ops size their dispatches by (docs/developing.md, "The loop budget"; the budget
// itself is measured on the device by tests/conformance/loop_budget_test.cpp).
#include <gtest/gtest.h>

#include "runtime/device_info.h"

namespace pvn3d {
namespace {

TEST(DeviceInfo, ReadsMesasReleaseFromDriverInfo) {
  EXPECT_EQ(parse_mesa_version("Mesa 22.3.6 (LLVM 15.0.6)"), 2203);
  EXPECT_EQ(parse_mesa_version("Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)"), 2500);
  EXPECT_EQ(parse_mesa_version("Mesa 24.2.8-1ubuntu1"), 2402);
  EXPECT_EQ(parse_mesa_version("550.54.14"), 0);
  EXPECT_EQ(parse_mesa_version("Mesa"), 0);
  EXPECT_EQ(parse_mesa_version("Mesa x.y"), 0);
  EXPECT_EQ(parse_mesa_version(""), 0);
}

TEST(DeviceInfo, LoopBudgetOnlyOnLavapipeBeforeMesa25) {
  EXPECT_EQ(driver_loop_budget(VK_DRIVER_ID_MESA_LLVMPIPE, "llvmpipe", 2203), 65535u);
  EXPECT_EQ(driver_loop_budget(VK_DRIVER_ID_MESA_LLVMPIPE, "llvmpipe", 2402), 65535u);
  EXPECT_EQ(driver_loop_budget(VK_DRIVER_ID_MESA_LLVMPIPE, "llvmpipe", 2500), 0u);
  // A release that cannot be read counts as limited: the limit only costs speed.
  EXPECT_EQ(driver_loop_budget(VK_DRIVER_ID_MESA_LLVMPIPE, "llvmpipe", 0), 65535u);
  EXPECT_EQ(driver_loop_budget(0, "llvmpipe", 2203), 65535u);  // before Vulkan 1.2: no id
  EXPECT_EQ(driver_loop_budget(VK_DRIVER_ID_MESA_RADV, "radv", 2203), 0u);
  EXPECT_EQ(driver_loop_budget(VK_DRIVER_ID_NVIDIA_PROPRIETARY, "NVIDIA", 0), 0u);
}

TEST(DeviceInfo, DriverVersionAsTheVendorEncodesIt) {
  EXPECT_EQ(driver_version_string(0x10005, VK_MAKE_API_VERSION(0, 0, 0, 1)), "0.0.1");
  EXPECT_EQ(driver_version_string(0x10DE, (550u << 22) | (54u << 14) | (14u << 6)), "550.54.14");
}

}  // namespace
}  // namespace pvn3d
