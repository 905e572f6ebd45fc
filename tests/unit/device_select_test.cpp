#include <gtest/gtest.h>

#include "runtime/device_info.h"
#include "runtime/error.h"

namespace pvn3d {
namespace {

DeviceInfo device(uint32_t index, const char* name, VkPhysicalDeviceType type) {
  DeviceInfo d;
  d.index = index;
  d.name = name;
  d.type = type;
  d.api_version = VK_API_VERSION_1_3;
  d.compute_queue_family = 0;
  return d;
}

std::string message_of(const std::vector<DeviceInfo>& list, const std::string& sel) {
  try {
    select_device(list, sel);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DeviceSelect, PrefersDiscreteOverIntegratedOverVirtualOverCpu) {
  std::vector<DeviceInfo> list = {device(0, "llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU),
                                  device(1, "virgl", VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU),
                                  device(2, "Intel UHD", VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU),
                                  device(3, "NVIDIA H100", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU)};
  EXPECT_EQ(select_device(list, ""), 3u);
  list.pop_back();
  EXPECT_EQ(select_device(list, ""), 2u);
  list.pop_back();
  EXPECT_EQ(select_device(list, ""), 1u);
  list.pop_back();
  EXPECT_EQ(select_device(list, ""), 0u);
}

TEST(DeviceSelect, TiesGoToTheLowerIndex) {
  std::vector<DeviceInfo> list = {device(0, "gpu a", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU),
                                  device(1, "gpu b", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU)};
  EXPECT_EQ(select_device(list, ""), 0u);
}

TEST(DeviceSelect, SelectorByIndexOrNameSubstring) {
  std::vector<DeviceInfo> list = {device(0, "NVIDIA H100", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU),
                                  device(1, "llvmpipe (LLVM 15)", VK_PHYSICAL_DEVICE_TYPE_CPU)};
  EXPECT_EQ(select_device(list, "1"), 1u);
  EXPECT_EQ(select_device(list, "LLVMPIPE"), 1u);
  EXPECT_EQ(select_device(list, "h100"), 0u);
  const std::string m = message_of(list, "radeon");
  EXPECT_NE(m.find("PVN3D_DEVICE='radeon'"), std::string::npos) << m;
  EXPECT_NE(m.find("llvmpipe"), std::string::npos) << m;  // the list of devices
  EXPECT_NE(message_of(list, "7").find("matches no Vulkan device"), std::string::npos);
}

TEST(DeviceSelect, SkipsUnusableDevices) {
  std::vector<DeviceInfo> list = {device(0, "old gpu", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU),
                                  device(1, "llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU)};
  list[0].api_version = VK_API_VERSION_1_0;
  EXPECT_EQ(select_device(list, ""), 1u);
  EXPECT_NE(message_of(list, "old").find("older than the 1.2"), std::string::npos);
  list[1].compute_queue_family = -1;
  EXPECT_NE(message_of(list, "").find("no usable Vulkan device"), std::string::npos);
}

TEST(DeviceSelect, NoDevicesNamesThePackages) {
  const std::string m = message_of({}, "");
  EXPECT_NE(m.find("mesa-vulkan-drivers"), std::string::npos) << m;
  EXPECT_NE(m.find("libvulkan1"), std::string::npos) << m;
}

}  // namespace
}  // namespace pvn3d

namespace pvn3d {
namespace {

// An index too large for any integer is no device (it used to escape as std::out_of_range
// "stoul"), and the message names where the selector came from.
TEST(DeviceSelect, AHugeIndexIsNoDeviceAndTheOriginIsNamed) {
  const std::vector<DeviceInfo> list = {
      device(0, "llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU),
      device(1, "NVIDIA H100", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU)};
  const std::string m = message_of(list, "99999999999999999999");
  EXPECT_NE(m.find("PVN3D_DEVICE='99999999999999999999' matches no Vulkan device (an index is 0 "
                   "to 1)"),
            std::string::npos)
      << m;
  EXPECT_EQ(select_device(list, "1", "--device"), 1u);
  try {
    select_device(list, "radeon", "--device");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--device='radeon' matches no Vulkan device"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pvn3d
