#include "runtime/device_info.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstring>
#include <sstream>

#include "runtime/error.h"

namespace pvn3d {

using namespace vkfn;

namespace {

constexpr uint32_t kRequiredApi = VK_API_VERSION_1_2;

int type_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 1;
    default:
      return 0;
  }
}

std::string lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string device_list(const std::vector<DeviceInfo>& devices) {
  std::ostringstream out;
  for (const DeviceInfo& d : devices) {
    out << "\n  " << d.index << ": " << d.name << " (" << device_type_name(d.type) << ")";
    std::string why = d.unusable_reason();
    if (!why.empty()) out << " - unusable: " << why;
  }
  return out.str();
}

const char* component_type_name(VkComponentTypeNV t) {
  switch (t) {
    case VK_COMPONENT_TYPE_FLOAT16_NV:
      return "f16";
    case VK_COMPONENT_TYPE_FLOAT32_NV:
      return "f32";
    case VK_COMPONENT_TYPE_FLOAT64_NV:
      return "f64";
    case VK_COMPONENT_TYPE_SINT8_NV:
      return "s8";
    case VK_COMPONENT_TYPE_UINT8_NV:
      return "u8";
    case VK_COMPONENT_TYPE_SINT32_NV:
      return "s32";
    case VK_COMPONENT_TYPE_UINT32_NV:
      return "u32";
    default:
      return "?";
  }
}

// The optional features (DeviceFeatures) and, with VK_NV_cooperative_matrix, its shapes.
void query_features(VkPhysicalDevice device, bool has_coopmat_ext, DeviceInfo& info) {
  if (info.api_version < VK_API_VERSION_1_2) return;  // Vulkan12Features needs 1.2
  VkPhysicalDeviceVulkan12Features v12{};
  v12.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES;
  VkPhysicalDeviceCooperativeMatrixFeaturesNV coopmat{};
  coopmat.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_COOPERATIVE_MATRIX_FEATURES_NV;
  VkPhysicalDeviceVulkan11Features v11{};
  v11.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES;
  v11.pNext = &v12;
  VkPhysicalDeviceFeatures2 features{};
  features.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
  features.pNext = &v11;
  // Only chained where the device lists the extension.
  if (has_coopmat_ext) v12.pNext = &coopmat;
  vkGetPhysicalDeviceFeatures2(device, &features);
  info.storage_buffer_16bit = v11.storageBuffer16BitAccess == VK_TRUE;
  info.features.shader_float16 = v12.shaderFloat16 == VK_TRUE;
  info.features.vulkan_memory_model = v12.vulkanMemoryModel == VK_TRUE;
  info.features.vulkan_memory_model_device_scope = v12.vulkanMemoryModelDeviceScope == VK_TRUE;
  if (!has_coopmat_ext || coopmat.cooperativeMatrix != VK_TRUE ||
      vkGetPhysicalDeviceCooperativeMatrixPropertiesNV == nullptr)
    return;

  VkPhysicalDeviceCooperativeMatrixPropertiesNV props{};
  props.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_COOPERATIVE_MATRIX_PROPERTIES_NV;
  VkPhysicalDeviceProperties2 props2{};
  props2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  props2.pNext = &props;
  vkGetPhysicalDeviceProperties2(device, &props2);
  info.features.cooperative_matrix_nv =
      (props.cooperativeMatrixSupportedStages & VK_SHADER_STAGE_COMPUTE_BIT) != 0;

  uint32_t count = 0;
  vkGetPhysicalDeviceCooperativeMatrixPropertiesNV(device, &count, nullptr);
  std::vector<VkCooperativeMatrixPropertiesNV> shapes(count);
  for (auto& shape : shapes)
    shape.sType = VK_STRUCTURE_TYPE_COOPERATIVE_MATRIX_PROPERTIES_NV;
  if (count > 0) vkGetPhysicalDeviceCooperativeMatrixPropertiesNV(device, &count, shapes.data());
  shapes.resize(count);
  for (const auto& p : shapes)
    info.coopmat_shapes.push_back(
        {p.MSize, p.NSize, p.KSize, p.AType, p.BType, p.CType, p.DType, p.scope});
}

}  // namespace

std::string CoopMatShape::str() const {
  return std::to_string(m) + "x" + std::to_string(n) + "x" + std::to_string(k) + " " +
         component_type_name(a) + "*" + component_type_name(b) + "+" + component_type_name(c) +
         "->" + component_type_name(d) + (scope == VK_SCOPE_SUBGROUP_NV ? "" : " (not subgroup)");
}

const char* device_type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "CPU";
    default:
      return "other";
  }
}

int parse_mesa_version(const std::string& driver_info) {
  const size_t at = driver_info.find("Mesa ");
  if (at == std::string::npos) return 0;
  int major = 0, minor = 0;
  size_t i = at + 5;
  auto digits = [&](int& out) {
    const size_t start = i;
    while (i < driver_info.size() && std::isdigit(static_cast<unsigned char>(driver_info[i])) &&
           i - start < 4)
      out = out * 10 + (driver_info[i++] - '0');
    return i > start;
  };
  if (!digits(major) || i >= driver_info.size() || driver_info[i++] != '.' || !digits(minor))
    return 0;
  return major * 100 + minor;
}

uint32_t driver_loop_budget(uint32_t driver_id, const std::string& driver_name, int mesa_version) {
  const bool llvmpipe = driver_id == VK_DRIVER_ID_MESA_LLVMPIPE || lower(driver_name) == "llvmpipe";
  // An llvmpipe whose release cannot be read is treated as limited: the limit only costs speed.
  return llvmpipe && (mesa_version == 0 || mesa_version < 2500) ? 65535u : 0u;
}

std::string driver_version_string(uint32_t vendor_id, uint32_t v) {
  if (vendor_id == 0x10DE)  // NVIDIA: 10.8.8.6 bits
    return std::to_string(v >> 22) + "." + std::to_string((v >> 14) & 0xFF) + "." +
           std::to_string((v >> 6) & 0xFF);
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

std::string api_version_string(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

std::string DeviceInfo::unusable_reason() const {
  if (api_version < kRequiredApi)
    return "Vulkan " + api_version_string(api_version) + " is older than the 1.2 we need";
  if (compute_queue_family < 0) return "no queue family supports compute";
  return {};
}

DeviceInfo query_device_info(VkPhysicalDevice device, uint32_t index) {
  DeviceInfo info;
  info.index = index;

  VkPhysicalDeviceDriverProperties driver{};
  driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
  VkPhysicalDeviceSubgroupProperties subgroup{};
  subgroup.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES;
  subgroup.pNext = &driver;
  VkPhysicalDevicePushDescriptorPropertiesKHR push{};
  push.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PUSH_DESCRIPTOR_PROPERTIES_KHR;
  push.pNext = &subgroup;
  VkPhysicalDeviceMaintenance3Properties maint3{};
  maint3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
  maint3.pNext = &push;
  VkPhysicalDeviceMaintenance4Properties maint4{};
  maint4.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_4_PROPERTIES;
  VkPhysicalDeviceProperties2 props{};
  props.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  props.pNext = &maint3;

  // Extensions first: the push-descriptor property struct is only filled when it is present.
  uint32_t ext_count = 0;
  vkEnumerateDeviceExtensionProperties(device, nullptr, &ext_count, nullptr);
  std::vector<VkExtensionProperties> exts(ext_count);
  vkEnumerateDeviceExtensionProperties(device, nullptr, &ext_count, exts.data());
  bool has_coopmat_ext = false;
  for (const auto& e : exts) {
    if (std::strcmp(e.extensionName, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME) == 0)
      info.has_push_descriptor = true;
    if (std::strcmp(e.extensionName, VK_NV_COOPERATIVE_MATRIX_EXTENSION_NAME) == 0)
      has_coopmat_ext = true;
  }

  VkPhysicalDeviceProperties basic{};
  vkGetPhysicalDeviceProperties(device, &basic);
  info.api_version = basic.apiVersion;
  // maxBufferSize arrived with Vulkan 1.3 (maintenance4); chaining its struct on an older device
  // would be invalid usage.
  const bool has_maint4 = basic.apiVersion >= VK_API_VERSION_1_3;
  if (has_maint4) {
    maint4.pNext = props.pNext;
    props.pNext = &maint4;
  }
  if (basic.apiVersion >= VK_API_VERSION_1_1) {
    vkGetPhysicalDeviceProperties2(device, &props);
  } else {
    props.properties = basic;
  }
  const VkPhysicalDeviceLimits& l = props.properties.limits;
  info.name = props.properties.deviceName;
  info.type = props.properties.deviceType;
  info.vendor_id = props.properties.vendorID;
  info.device_id = props.properties.deviceID;
  std::copy(std::begin(props.properties.pipelineCacheUUID),
            std::end(props.properties.pipelineCacheUUID), info.pipeline_cache_uuid.begin());
  info.driver_version = props.properties.driverVersion;
  if (basic.apiVersion >= VK_API_VERSION_1_2) {
    info.driver_name = driver.driverName;
    info.driver_info = driver.driverInfo;
    info.driver_id = static_cast<uint32_t>(driver.driverID);
  }
  info.mesa_version = parse_mesa_version(info.driver_info);
  info.loop_budget = driver_loop_budget(info.driver_id, info.driver_name, info.mesa_version);

  DeviceLimits& lim = info.limits;
  lim.max_storage_buffer_range = l.maxStorageBufferRange;
  lim.min_storage_buffer_offset_alignment = l.minStorageBufferOffsetAlignment;
  lim.max_texel_buffer_elements = l.maxTexelBufferElements;
  lim.min_texel_buffer_offset_alignment = l.minTexelBufferOffsetAlignment;
  lim.max_memory_allocation_size = maint3.maxMemoryAllocationSize;
  // Before 1.3 only the allocation size bounds a buffer (we bind each buffer to one allocation).
  lim.max_buffer_size = has_maint4 ? maint4.maxBufferSize : maint3.maxMemoryAllocationSize;
  lim.non_coherent_atom_size = l.nonCoherentAtomSize;
  lim.max_compute_shared_memory_size = l.maxComputeSharedMemorySize;
  lim.max_compute_workgroup_invocations = l.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    lim.max_compute_workgroup_size[i] = l.maxComputeWorkGroupSize[i];
    lim.max_compute_workgroup_count[i] = l.maxComputeWorkGroupCount[i];
  }
  lim.max_push_constants_size = l.maxPushConstantsSize;
  lim.max_per_stage_storage_buffers = l.maxPerStageDescriptorStorageBuffers;
  lim.max_per_stage_sampled_images = l.maxPerStageDescriptorSampledImages;
  lim.max_push_descriptors = info.has_push_descriptor ? push.maxPushDescriptors : 0;
  lim.subgroup_size = subgroup.subgroupSize;
  if (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT)
    lim.subgroup_compute_ops = subgroup.supportedOperations;
  lim.timestamp_period_ns = l.timestampPeriod;
  query_features(device, has_coopmat_ext, info);

  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(device, &mem);
  for (uint32_t i = 0; i < mem.memoryHeapCount; ++i) {
    if (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.device_local_bytes += mem.memoryHeaps[i].size;
  }

  uint32_t qcount = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &qcount, nullptr);
  std::vector<VkQueueFamilyProperties> queues(qcount);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &qcount, queues.data());
  // Prefer a compute family that also has timestamps, so profiling works.
  for (uint32_t i = 0; i < qcount; ++i) {
    if (!(queues[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
    if (info.compute_queue_family < 0 ||
        (info.timestamp_valid_bits == 0 && queues[i].timestampValidBits > 0)) {
      info.compute_queue_family = static_cast<int>(i);
      info.timestamp_valid_bits = queues[i].timestampValidBits;
    }
  }
  return info;
}

uint32_t select_device(const std::vector<DeviceInfo>& devices, const std::string& selector,
                       const std::string& origin) {
  if (devices.empty()) {
    throw Error(
        "no Vulkan device found: the loader sees no driver. Install mesa-vulkan-drivers "
        "(software Vulkan, lavapipe) or your GPU vendor's Vulkan driver, and libvulkan1; "
        "check VK_ICD_FILENAMES / VK_DRIVER_FILES if you set them");
  }
  if (!selector.empty()) {
    const bool numeric = std::all_of(selector.begin(), selector.end(), [](char c) {
      return std::isdigit(static_cast<unsigned char>(c));
    });
    const DeviceInfo* match = nullptr;
    if (numeric) {
      // from_chars, not stoul: an index too large for any integer is simply no device.
      unsigned long long wanted = 0;
      const auto [end, error] =
          std::from_chars(selector.data(), selector.data() + selector.size(), wanted);
      if (error == std::errc() && end == selector.data() + selector.size())
        for (const auto& d : devices)
          if (d.index == wanted) match = &d;
    } else {
      for (const auto& d : devices) {
        if (lower(d.name).find(lower(selector)) != std::string::npos) {
          match = &d;
          break;
        }
      }
    }
    if (match == nullptr)
      throw Error(
          origin + "='" + selector + "' matches no Vulkan device" +
          (numeric ? " (an index is 0 to " + std::to_string(devices.size() - 1) + ")" : "") +
          "; the devices are:" + device_list(devices));
    std::string why = match->unusable_reason();
    if (!why.empty())
      throw Error(origin + "='" + selector + "' selects '" + match->name +
                  "', which cannot be used: " + why);
    return match->index;
  }
  const DeviceInfo* best = nullptr;
  for (const auto& d : devices) {
    if (!d.unusable_reason().empty()) continue;
    if (best == nullptr || type_rank(d.type) > type_rank(best->type)) best = &d;
  }
  if (best == nullptr)
    throw Error("no usable Vulkan device; the devices are:" + device_list(devices));
  return best->index;
}

std::string describe_device(const DeviceInfo& d) {
  const DeviceLimits& l = d.limits;
  std::ostringstream out;
  auto mib = [](uint64_t b) { return std::to_string(b >> 20) + " MiB"; };
  out << d.index << ": " << d.name << "\n"
      << "   type            " << device_type_name(d.type) << "\n"
      << "   driver          " << (d.driver_name.empty() ? "?" : d.driver_name) << " ("
      << d.driver_info << "), driverVersion "
      << driver_version_string(d.vendor_id, d.driver_version) << "\n"
      << "   loop budget     "
      << (d.loop_budget ? std::to_string(d.loop_budget) + " iterations per SIMD group and dispatch"
                        : std::string("none"))
      << "\n"
      << "   vulkan          " << api_version_string(d.api_version) << "\n"
      << "   device memory   " << mib(d.device_local_bytes) << "\n"
      << "   storage range   " << mib(l.max_storage_buffer_range)
      << " max per binding, offsets aligned to " << l.min_storage_buffer_offset_alignment << " B\n"
      << "   texel buffers   " << l.max_texel_buffer_elements
      << " elements max, offsets aligned to " << l.min_texel_buffer_offset_alignment << " B\n"
      << "   allocation      " << mib(l.max_memory_allocation_size) << " max\n"
      << "   shared memory   " << l.max_compute_shared_memory_size << " B per workgroup\n"
      << "   workgroup       " << l.max_compute_workgroup_invocations << " invocations, size "
      << l.max_compute_workgroup_size[0] << "x" << l.max_compute_workgroup_size[1] << "x"
      << l.max_compute_workgroup_size[2] << ", count " << l.max_compute_workgroup_count[0] << "x"
      << l.max_compute_workgroup_count[1] << "x" << l.max_compute_workgroup_count[2] << "\n"
      << "   subgroup size   " << l.subgroup_size << ", compute ops 0x" << std::hex
      << l.subgroup_compute_ops << std::dec << "\n"
      << "   float16         " << (d.features.shader_float16 ? "yes" : "no") << ", 16-bit storage "
      << (d.storage_buffer_16bit ? "yes" : "no") << ", Vulkan memory model "
      << (d.features.vulkan_memory_model
              ? (d.features.vulkan_memory_model_device_scope ? "yes (device scope)" : "yes")
              : "no")
      << "\n"
      << "   coop matrix     " << (d.features.cooperative_matrix_nv ? "" : "no");
  for (size_t i = 0; d.features.cooperative_matrix_nv && i < d.coopmat_shapes.size(); ++i)
    out << (i ? ", " : "") << d.coopmat_shapes[i].str();
  out << "\n"
      << "   push constants  " << l.max_push_constants_size << " B\n"
      << "   push descriptor " << (d.has_push_descriptor ? "yes" : "no") << "\n"
      << "   timestamps      " << d.timestamp_valid_bits << " valid bits, " << l.timestamp_period_ns
      << " ns per tick\n";
  std::string why = d.unusable_reason();
  if (!why.empty()) out << "   UNUSABLE        " << why << "\n";
  return out.str();
}

}  // namespace pvn3d
