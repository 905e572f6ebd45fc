// The validation harness itself: the layer is on, and a message fails the test that caused it.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include "runtime/vulkan_api.h"
#include "tests/support/device_test.h"

namespace pvn3d::test {
namespace {

using namespace vkfn;

TEST_F(DeviceTest, ValidationLayerIsOn) {
  EXPECT_TRUE(ctx().validation_enabled());
}

TEST_F(DeviceTest, AnInvalidCallFailsTheTest) {
  // A buffer with no usage flags breaks VUID-VkBufferCreateInfo-usage-requiredbitmask; the driver
  // does not care, the layer must.
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = 64;
  info.usage = 0;
  VkBuffer buffer = VK_NULL_HANDLE;
  vkCreateBuffer(ctx().device(), &info, nullptr, &buffer);
  if (buffer) vkDestroyBuffer(ctx().device(), buffer, nullptr);
  ASSERT_GT(ctx().validation_message_count(), 0u) << "the layer reported nothing";
  // The same check DeviceTest::TearDown runs turns the message into a test failure...
  EXPECT_NONFATAL_FAILURE(check_validation_clean(), "VUID-VkBufferCreateInfo-usage");
  // ...and leaves nothing behind for TearDown.
  EXPECT_EQ(ctx().validation_message_count(), 0u);
}

}  // namespace
}  // namespace pvn3d::test
