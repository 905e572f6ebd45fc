// kernels/precision.h: which feature dtype a precision gives on which device, and its names.
#include <gtest/gtest.h>

#include "kernels/precision.h"
#include "runtime/error.h"

namespace pvn3d {
namespace {

using kernels::Precision;

DeviceInfo device(VkPhysicalDeviceType type, bool storage16) {
  DeviceInfo d;
  d.name = "test device";
  d.type = type;
  d.storage_buffer_16bit = storage16;
  return d;
}

TEST(Precision, AutoIsFp32OnCpuDevicesAndFp16OnGpusWithHalfStorage) {
  EXPECT_EQ(kernels::feature_dtype(Precision::kAuto, device(VK_PHYSICAL_DEVICE_TYPE_CPU, true)),
            DType::kF32);
  EXPECT_EQ(
      kernels::feature_dtype(Precision::kAuto, device(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, true)),
      DType::kF16);
  EXPECT_EQ(kernels::feature_dtype(Precision::kAuto,
                                   device(VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, false)),
            DType::kF32);
}

TEST(Precision, ExplicitChoicesAreKeptOrRefusedNamingTheDevice) {
  EXPECT_EQ(
      kernels::feature_dtype(Precision::kFp32, device(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, true)),
      DType::kF32);
  EXPECT_EQ(kernels::feature_dtype(Precision::kFp16, device(VK_PHYSICAL_DEVICE_TYPE_CPU, true)),
            DType::kF16);
  try {
    kernels::feature_dtype(Precision::kFp16, device(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, false));
    FAIL() << "fp16 accepted on a device without 16-bit storage";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'test device'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("storageBuffer16BitAccess"), std::string::npos);
  }
}

TEST(Precision, NamesParseAndUnknownOnesAreListed) {
  EXPECT_EQ(kernels::parse_precision("fp16"), Precision::kFp16);
  EXPECT_STREQ(kernels::precision_name(Precision::kFp32), "fp32");
  try {
    kernels::parse_precision("bf16");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fp16"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pvn3d
