// What a caller sees when the device fails: every VkResult becomes a VulkanError that names the
// call, the code and, for the failures a user can act on, what it means. (A lost device or an
// exhausted heap cannot be provoked on demand; the mapping from the code is what is tested.)
#include <gtest/gtest.h>

#include "runtime/error.h"

namespace pvn3d {
namespace {

std::string message(VkResult r, const char* call) {
  try {
    vk_check(r, call);
  } catch (const VulkanError& e) {
    EXPECT_EQ(e.result(), r);
    return e.what();
  }
  return "(no error)";
}

TEST(VulkanErrors, NameTheCallTheCodeAndTheMeaning) {
  EXPECT_EQ(message(VK_SUCCESS, "vkQueueSubmit"), "(no error)");
  const std::string lost = message(VK_ERROR_DEVICE_LOST, "vkQueueSubmit");
  EXPECT_NE(lost.find("vkQueueSubmit failed: VK_ERROR_DEVICE_LOST (-4)"), std::string::npos)
      << lost;
  EXPECT_NE(lost.find("the device was lost"), std::string::npos) << lost;
  const std::string oom = message(VK_ERROR_OUT_OF_DEVICE_MEMORY, "vkAllocateMemory");
  EXPECT_NE(oom.find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << oom;
  EXPECT_NE(oom.find("out of memory"), std::string::npos) << oom;
  EXPECT_NE(message(static_cast<VkResult>(-12345), "vkFoo").find("-12345"), std::string::npos);
}

}  // namespace
}  // namespace pvn3d
