// DeviceLimits::subgroup_compute_ops, read from VkPhysicalDeviceSubgroupProperties: Vulkan 1.1
// requires basic subgroup operations in compute shaders, so every device we run on reports them.
#include <gtest/gtest.h>

#include "tests/support/device_test.h"

namespace pvn3d::test {
namespace {

TEST_F(DeviceTest, SubgroupOperationsOfComputeShadersAreReported) {
  const DeviceInfo& info = ctx().info();
  ASSERT_GE(info.api_version, VK_API_VERSION_1_1);
  EXPECT_TRUE(info.limits.subgroup_compute_ops & VK_SUBGROUP_FEATURE_BASIC_BIT)
      << "subgroup_compute_ops = " << info.limits.subgroup_compute_ops;
  EXPECT_GE(info.limits.subgroup_size, 1u);
}

}  // namespace
}  // namespace pvn3d::test
