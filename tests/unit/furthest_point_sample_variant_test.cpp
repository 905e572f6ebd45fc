// resolve_fps_variant: which FPS variant runs on which device, the forced name (PVN3D_FPS) and the
// errors, on hand-made DeviceInfos (no device needed). That the variants agree with the CPU
// reference is tests/conformance/furthest_point_sample_test.cpp.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "kernels/furthest_point_sample.h"

namespace pvn3d::test {
namespace {

using kernels::FpsVariant;
using kernels::resolve_fps_variant;

constexpr uint32_t kBasic = VK_SUBGROUP_FEATURE_BASIC_BIT;
constexpr uint32_t kArithmetic = VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;

DeviceInfo device(VkPhysicalDeviceType type, uint32_t subgroup_ops) {
  DeviceInfo d;
  d.name = type == VK_PHYSICAL_DEVICE_TYPE_CPU ? "a CPU device" : "a GPU";
  d.type = type;
  d.limits.subgroup_size = 32;
  d.limits.subgroup_compute_ops = subgroup_ops;
  return d;
}

const DeviceInfo kGpu = device(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, kBasic | kArithmetic);
const DeviceInfo kCpu = device(VK_PHYSICAL_DEVICE_TYPE_CPU, kBasic | kArithmetic);

std::string error_of(FpsVariant requested, const std::string& forced, const DeviceInfo& d,
                     uint32_t n, uint32_t local) {
  try {
    resolve_fps_variant(requested, forced, d, n, local);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(FpsVariantChoice, AutoTakesSubgroupWhereTheDeviceHasItsOperations) {
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "", kGpu, 12288, 1024), FpsVariant::kSubgroup);
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "", kCpu, 12288, 64), FpsVariant::kSubgroup);
  for (uint32_t ops : {0u, kBasic, kArithmetic}) {
    for (VkPhysicalDeviceType type :
         {VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, VK_PHYSICAL_DEVICE_TYPE_CPU}) {
      EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "", device(type, ops), 12288, 1024),
                FpsVariant::kLoop)
          << "subgroup ops " << ops << ", device type " << type;
    }
  }
}

TEST(FpsVariantChoice, AutoTakesStepWhenTheCloudDoesNotFitOneWorkgroup) {
  // 256 points per invocation is the most the single-workgroup variants hold.
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "", kGpu, 256 * 1024, 1024),
            FpsVariant::kSubgroup);
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "", kGpu, 256 * 1024 + 1, 1024),
            FpsVariant::kStep);
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "", kCpu, 256 * 64 + 1, 64), FpsVariant::kStep);
}

TEST(FpsVariantChoice, TheForcedNameAppliesOnlyWhereTheOptionIsAuto) {
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "loop", kCpu, 100, 64), FpsVariant::kLoop);
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kAuto, "step", kGpu, 100, 64), FpsVariant::kStep);
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kLoop, "subgroup", kGpu, 100, 64), FpsVariant::kLoop);
  const std::string unknown = error_of(FpsVariant::kAuto, "warp", kGpu, 100, 64);
  EXPECT_NE(unknown.find("warp"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("subgroup"), std::string::npos) << unknown;  // the valid names
}

TEST(FpsVariantChoice, ForcingSubgroupWithoutItsOperationsNamesWhatIsMissing) {
  const DeviceInfo no_arithmetic = device(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, kBasic);
  const DeviceInfo none = device(VK_PHYSICAL_DEVICE_TYPE_CPU, 0);
  const std::string by_option = error_of(FpsVariant::kSubgroup, "", no_arithmetic, 100, 64);
  EXPECT_NE(by_option.find("lacks subgroup arithmetic"), std::string::npos) << by_option;
  EXPECT_NE(by_option.find("a GPU"), std::string::npos) << by_option;
  const std::string by_name = error_of(FpsVariant::kAuto, "subgroup", none, 100, 64);
  EXPECT_NE(by_name.find("lacks subgroup basic and arithmetic"), std::string::npos) << by_name;
}

TEST(FpsVariantChoice, ForcedSingleWorkgroupVariantsRefuseCloudsTooLargeForThem) {
  for (FpsVariant v : {FpsVariant::kLoop, FpsVariant::kSubgroup}) {
    const std::string e = error_of(v, "", kGpu, 256 * 64 + 1, 64);
    EXPECT_NE(e.find("257 points per invocation"), std::string::npos) << e;
  }
  EXPECT_EQ(resolve_fps_variant(FpsVariant::kStep, "", kGpu, 1 << 20, 64), FpsVariant::kStep);
}

}  // namespace
}  // namespace pvn3d::test
