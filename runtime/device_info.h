// What we know about a physical device before (and after) opening it: identity, type and the
// limits that decide how our kernels are tiled and bound.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/vulkan_api.h"

namespace pvn3d {

struct DeviceLimits {
  uint64_t max_storage_buffer_range = 0;
  uint64_t min_storage_buffer_offset_alignment = 0;
  uint64_t max_texel_buffer_elements = 0;
  uint64_t min_texel_buffer_offset_alignment = 0;
  uint64_t max_memory_allocation_size = 0;
  uint64_t max_buffer_size = 0;
  uint64_t non_coherent_atom_size = 0;
  uint32_t max_compute_shared_memory_size = 0;
  uint32_t max_compute_workgroup_invocations = 0;
  std::array<uint32_t, 3> max_compute_workgroup_size{};
  std::array<uint32_t, 3> max_compute_workgroup_count{};
  uint32_t max_push_constants_size = 0;
  uint32_t max_per_stage_storage_buffers = 0;
  uint32_t max_per_stage_sampled_images = 0;  // uniform texel buffers count against this
  uint32_t max_push_descriptors = 0;          // 0 when VK_KHR_push_descriptor is absent
  uint32_t subgroup_size = 0;
  // VkSubgroupFeatureFlags a compute shader may use (0 when compute is not a supported stage).
  uint32_t subgroup_compute_ops = 0;
  float timestamp_period_ns = 0;
};

// One shape the device's cooperative-matrix units multiply at subgroup scope, as
// vkGetPhysicalDeviceCooperativeMatrixPropertiesNV lists it: D (M x N) = A (M x K) B (K x N) + C.
struct CoopMatShape {
  uint32_t m = 0, n = 0, k = 0;
  VkComponentTypeNV a = VK_COMPONENT_TYPE_FLOAT16_NV;
  VkComponentTypeNV b = VK_COMPONENT_TYPE_FLOAT16_NV;
  VkComponentTypeNV c = VK_COMPONENT_TYPE_FLOAT32_NV;
  VkComponentTypeNV d = VK_COMPONENT_TYPE_FLOAT32_NV;
  VkScopeNV scope = VK_SCOPE_SUBGROUP_NV;
  // "16x16x16 f16*f16+f32->f32"
  std::string str() const;
};

// Optional device features some shader variants need, as the device reports them (and, once a
// Context opened the device, only those it enabled: runtime/context.cpp).
struct DeviceFeatures {
  bool shader_float16 = false;       // VkPhysicalDeviceVulkan12Features::shaderFloat16
  bool vulkan_memory_model = false;  // VkPhysicalDeviceVulkan12Features::vulkanMemoryModel
  // ...::vulkanMemoryModelDeviceScope: with the memory model enabled, the shaders that use device
  // scope (barriers and atomics across workgroups) are valid only when this is enabled too.
  bool vulkan_memory_model_device_scope = false;
  // VK_NV_cooperative_matrix is listed, its cooperativeMatrix feature is on and compute shaders
  // may use it (cooperativeMatrixSupportedStages).
  bool cooperative_matrix_nv = false;
};

struct DeviceInfo {
  uint32_t index = 0;  // position in vkEnumeratePhysicalDevices
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  std::string driver_name;      // VkPhysicalDeviceDriverProperties
  std::string driver_info;      // "Mesa 22.3.6 (LLVM 15.0.6)" on lavapipe
  uint32_t driver_id = 0;       // VkDriverId, 0 when unknown
  uint32_t driver_version = 0;  // VkPhysicalDeviceProperties::driverVersion, vendor-encoded
  // Mesa's release as major * 100 + minor (2203 for 22.3), from driver_info; 0 for other drivers.
  int mesa_version = 0;
  // Loop iterations a SIMD group may run in one dispatch before the driver silently ends its
  // loops (docs/developing.md, "The loop budget"), 0 when there is no such limit: 65535 on
  // lavapipe (llvmpipe) before Mesa 25 (measured on 22.3; 25.0 has none; the releases between
  // were not measured and are treated as limited).
  uint32_t loop_budget = 0;
  uint32_t api_version = 0;
  uint32_t vendor_id = 0;
  uint32_t device_id = 0;
  // VkPhysicalDeviceProperties::pipelineCacheUUID: pipeline cache data is valid only for the
  // device and driver build with the same UUID.
  std::array<uint8_t, VK_UUID_SIZE> pipeline_cache_uuid{};
  uint64_t device_local_bytes = 0;
  DeviceLimits limits;
  bool has_push_descriptor = false;
  // 16-bit storage buffers (storageBuffer16BitAccess) are all an fp16 plan needs: its shaders
  // load and store float16_t and compute in fp32 (shaders/include/precision.glsl), which takes
  // only the StorageBuffer16BitAccess capability (fp16 arithmetic, features.shader_float16, is for
  // the cooperative matrices).
  bool storage_buffer_16bit = false;
  DeviceFeatures features;
  // Every shape VK_NV_cooperative_matrix lists (empty without it), in the driver's order.
  std::vector<CoopMatShape> coopmat_shapes;
  int compute_queue_family = -1;  // -1: no queue family can run compute
  uint32_t timestamp_valid_bits = 0;

  // Whether compute shaders have every VkSubgroupFeatureFlagBits in `ops`.
  bool has_subgroup_ops(uint32_t ops) const {
    return limits.subgroup_size > 0 && (limits.subgroup_compute_ops & ops) == ops;
  }
  // Why this device cannot be used, or empty when it can.
  std::string unusable_reason() const;
  bool is_cpu() const { return type == VK_PHYSICAL_DEVICE_TYPE_CPU; }
  bool supports_fp16_storage() const { return storage_buffer_16bit; }
};

const char* device_type_name(VkPhysicalDeviceType type);
// Mesa's release in driver_info ("Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)" -> 2500), 0 when absent.
int parse_mesa_version(const std::string& driver_info);
// The loop budget of a driver (see DeviceInfo::loop_budget).
uint32_t driver_loop_budget(uint32_t driver_id, const std::string& driver_name, int mesa_version);
// driverVersion as the vendor encodes it ("0.0.1" for lavapipe, "550.54.14" for NVIDIA).
std::string driver_version_string(uint32_t vendor_id, uint32_t driver_version);
std::string api_version_string(uint32_t version);

// Reads properties, limits, extensions and queues of `device`.
DeviceInfo query_device_info(VkPhysicalDevice device, uint32_t index);

// Picks the device to use. `selector` empty: the best usable one, discrete > integrated > virtual
// > CPU, ties to the lower index. Otherwise a decimal index or a case-insensitive substring of the
// name. Throws pvn3d::Error listing the devices when nothing fits.
// `origin` names where the selector came from in the errors ("PVN3D_DEVICE", "--device").
uint32_t select_device(const std::vector<DeviceInfo>& devices, const std::string& selector,
                       const std::string& origin = "PVN3D_DEVICE");

// One block of text per device, the way `pvn3d devices` prints them.
std::string describe_device(const DeviceInfo& info);

}  // namespace pvn3d
