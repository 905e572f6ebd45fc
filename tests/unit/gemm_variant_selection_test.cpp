// Which GEMM variants are offered for a device (kernels/gemm.h): gemm_tuning_candidates,
// gemm_variant_unavailable and gemm_coopmat_shape on DeviceInfo values built by hand,
// lavapipe-like, NVIDIA-like with and without VK_NV_cooperative_matrix, and devices that lack one
// capability.
#include <gtest/gtest.h>

#include <vector>

#include "kernels/gemm.h"

namespace pvn3d {
namespace {

using kernels::GemmVariant;

constexpr uint32_t kAllSubgroupOps =
    VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_VOTE_BIT |
    VK_SUBGROUP_FEATURE_ARITHMETIC_BIT | VK_SUBGROUP_FEATURE_BALLOT_BIT |
    VK_SUBGROUP_FEATURE_SHUFFLE_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT;

// What lavapipe 22.3 reports (pvn3d devices, vulkaninfo): CPU, subgroup size 8, no coopmat.
DeviceInfo lavapipe() {
  DeviceInfo d;
  d.name = "llvmpipe (LLVM 15.0.6, 256 bits)";
  d.type = VK_PHYSICAL_DEVICE_TYPE_CPU;
  d.limits.subgroup_size = 8;
  d.limits.subgroup_compute_ops = kAllSubgroupOps;
  d.limits.max_compute_shared_memory_size = 32768;
  d.limits.max_compute_workgroup_invocations = 1024;
  d.limits.max_compute_workgroup_size = {1024, 1024, 1024};
  return d;
}

CoopMatShape shape(uint32_t m, uint32_t n, uint32_t k, VkComponentTypeNV ab, VkComponentTypeNV cd) {
  CoopMatShape s;
  s.m = m;
  s.n = n;
  s.k = k;
  s.a = s.b = ab;
  s.c = s.d = cd;
  return s;
}

// A discrete GPU with subgroups of 32 and, when `coopmat`, the shapes an NVIDIA driver lists
// (fp16 16x8x16 before 16x16x16, fp16 accumulation, int8), in that order.
DeviceInfo nvidia(bool coopmat) {
  DeviceInfo d;
  d.name = "NVIDIA H100 PCIe";
  d.type = VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU;
  d.limits.subgroup_size = 32;
  d.limits.subgroup_compute_ops = kAllSubgroupOps;
  d.limits.max_compute_shared_memory_size = 49152;
  d.limits.max_compute_workgroup_invocations = 1024;
  d.limits.max_compute_workgroup_size = {1024, 1024, 64};
  d.features.shader_float16 = true;
  d.features.vulkan_memory_model = true;
  d.features.vulkan_memory_model_device_scope = true;
  if (coopmat) {
    d.features.cooperative_matrix_nv = true;
    d.coopmat_shapes = {
        shape(16, 8, 16, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT16_NV),
        shape(16, 8, 16, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT32_NV),
        shape(16, 8, 8, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT32_NV),
        shape(16, 16, 16, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT32_NV),
        shape(8, 8, 32, VK_COMPONENT_TYPE_SINT8_NV, VK_COMPONENT_TYPE_SINT32_NV),
    };
  }
  return d;
}

std::vector<GemmVariant> texel_then(std::vector<GemmVariant> more) {
  std::vector<GemmVariant> v = {GemmVariant::kTexel, GemmVariant::kTexel8x4, GemmVariant::kTexel4x8,
                                GemmVariant::kTexel4x4};
  v.insert(v.end(), more.begin(), more.end());
  return v;
}

TEST(GemmVariantSelection, NamesParseBothWays) {
  EXPECT_EQ(kernels::parse_gemm_variant("subgroup"), GemmVariant::kSubgroup);
  EXPECT_EQ(kernels::parse_gemm_variant("coopmat"), GemmVariant::kCoopMat);
  EXPECT_STREQ(kernels::gemm_variant_name(GemmVariant::kSubgroup), "subgroup");
  EXPECT_STREQ(kernels::gemm_variant_name(GemmVariant::kCoopMat), "coopmat");
  try {
    kernels::parse_gemm_variant("coopmatrix");
    FAIL() << "an unknown name parsed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coopmat"), std::string::npos) << e.what();
  }
}

// lavapipe keeps the texel blocks only, fp16 allowed or not.
TEST(GemmVariantSelection, LavapipeTimesTheTexelBlocksOnly) {
  const DeviceInfo d = lavapipe();
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, true, false), texel_then({}));
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, true, true), texel_then({}));
  // It can run gemm_subgroup (forced, and in the conformance suite), but not gemm_coopmat.
  EXPECT_EQ(kernels::gemm_variant_unavailable(GemmVariant::kSubgroup, d, false), "");
  EXPECT_NE(kernels::gemm_variant_unavailable(GemmVariant::kCoopMat, d, true)
                .find("needs VK_NV_cooperative_matrix"),
            std::string::npos);
  EXPECT_FALSE(kernels::gemm_coopmat_shape(d).has_value());
}

TEST(GemmVariantSelection, GpuWithoutCoopmatTimesTiledAndSubgroup) {
  const DeviceInfo d = nvidia(false);
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, true, true),
            texel_then({GemmVariant::kTiled, GemmVariant::kSubgroup}));
  // x too large for a texel buffer: no texel block.
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, false, false),
            (std::vector<GemmVariant>{GemmVariant::kTiled, GemmVariant::kSubgroup}));
}

TEST(GemmVariantSelection, GpuWithCoopmatOffersItOnlyForFp16Operands) {
  const DeviceInfo d = nvidia(true);
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, true, false),
            texel_then({GemmVariant::kTiled, GemmVariant::kSubgroup}));
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, true, true),
            texel_then({GemmVariant::kTiled, GemmVariant::kSubgroup, GemmVariant::kCoopMat}));
  const std::string refused = kernels::gemm_variant_unavailable(GemmVariant::kCoopMat, d, false);
  EXPECT_NE(refused.find("allow_fp16_operands"), std::string::npos) << refused;
  EXPECT_EQ(kernels::gemm_variant_unavailable(GemmVariant::kCoopMat, d, true), "");
}

// 16x16x16 fp16 -> fp32 is preferred although the driver lists 16x8x16 first; shapes that
// accumulate in fp16 or multiply int8 are never taken.
TEST(GemmVariantSelection, CoopmatPrefers16x16x16Fp32Accumulation) {
  const auto s = kernels::gemm_coopmat_shape(nvidia(true));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->str(), "16x16x16 f16*f16+f32->f32");
  EXPECT_EQ(s->c, VK_COMPONENT_TYPE_FLOAT32_NV);
}

TEST(GemmVariantSelection, CoopmatFallsBackTo16x8x16ThenToAnyFittingShape) {
  DeviceInfo d = nvidia(true);
  d.coopmat_shapes.erase(d.coopmat_shapes.begin() + 3);  // no 16x16x16
  EXPECT_EQ(kernels::gemm_coopmat_shape(d)->str(), "16x8x16 f16*f16+f32->f32");
  // Only 16x8x8 and a 64x64x64 too large for 48 KiB of shared memory (2 x 64 x 256 B of fp16
  // slices + 128 x 128 x 4 B of fp32 tile = 96 KiB): the 16x8x8 one.
  // A 4-row shape (loads not 16-byte aligned) is passed over as well.
  d.coopmat_shapes = {shape(4, 8, 8, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT32_NV),
                      shape(64, 64, 64, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT32_NV),
                      shape(16, 8, 8, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT32_NV)};
  EXPECT_EQ(kernels::gemm_coopmat_shape(d)->str(), "16x8x8 f16*f16+f32->f32");
}

TEST(GemmVariantSelection, CoopmatWithoutAnFp32AccumulatingShapeIsNotOffered) {
  DeviceInfo d = nvidia(true);
  d.coopmat_shapes = {shape(16, 8, 16, VK_COMPONENT_TYPE_FLOAT16_NV, VK_COMPONENT_TYPE_FLOAT16_NV)};
  EXPECT_FALSE(kernels::gemm_coopmat_shape(d).has_value());
  const std::string why = kernels::gemm_variant_unavailable(GemmVariant::kCoopMat, d, true);
  EXPECT_NE(why.find("lists 16x8x16 f16*f16+f16->f16"), std::string::npos) << why;
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, false, true),
            (std::vector<GemmVariant>{GemmVariant::kTiled, GemmVariant::kSubgroup}));
}

// Each capability the coopmat shader needs, missing on its own, is named.
TEST(GemmVariantSelection, CoopmatNamesTheMissingFeature) {
  struct Missing {
    void (*remove)(DeviceInfo&);
    const char* named;
  };
  const Missing cases[] = {
      {[](DeviceInfo& d) { d.features.cooperative_matrix_nv = false; }, "VK_NV_cooperative_matrix"},
      {[](DeviceInfo& d) { d.features.shader_float16 = false; }, "shaderFloat16"},
      {[](DeviceInfo& d) { d.features.vulkan_memory_model = false; }, "vulkanMemoryModel"},
      {[](DeviceInfo& d) { d.features.vulkan_memory_model_device_scope = false; },
       "vulkanMemoryModelDeviceScope"},
      {[](DeviceInfo& d) { d.limits.subgroup_compute_ops = 0; }, "subgroup basic"},
  };
  for (const Missing& c : cases) {
    DeviceInfo d = nvidia(true);
    c.remove(d);
    const std::string why = kernels::gemm_variant_unavailable(GemmVariant::kCoopMat, d, true);
    EXPECT_NE(why.find(c.named), std::string::npos) << why;
    EXPECT_NE(why.find("GEMM variant 'coopmat'"), std::string::npos) << why;
  }
}

TEST(GemmVariantSelection, SubgroupNeedsShuffleInCompute) {
  DeviceInfo d = nvidia(false);
  d.limits.subgroup_compute_ops = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_BALLOT_BIT;
  const std::string why = kernels::gemm_variant_unavailable(GemmVariant::kSubgroup, d, false);
  EXPECT_NE(why.find("shuffle"), std::string::npos) << why;
  EXPECT_NE(why.find("NVIDIA H100 PCIe"), std::string::npos) << why;
  EXPECT_NE(why.find("compute ops 0x9"), std::string::npos) << why;  // BASIC 0x1 | BALLOT 0x8
  EXPECT_EQ(kernels::gemm_tuning_candidates(d, false, false),
            (std::vector<GemmVariant>{GemmVariant::kTiled}));
}

// 4 subgroups per coopmat workgroup where the device allows as many invocations, else one.
TEST(GemmVariantSelection, CoopmatWorkgroupIsFourSubgroups) {
  DeviceInfo d = nvidia(true);
  EXPECT_EQ(kernels::gemm_coopmat_workgroup(d), 128u);
  d.limits.subgroup_size = 64;
  d.limits.max_compute_workgroup_invocations = 128;
  EXPECT_EQ(kernels::gemm_coopmat_workgroup(d), 64u);
}

}  // namespace
}  // namespace pvn3d
