#include "runtime/context.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "runtime/driver_pinning.h"
#include "runtime/error.h"
#include "runtime/pipeline.h"
#include "runtime/pipeline_cache_file.h"
#include "runtime/variant_tuner.h"

namespace pvn3d {

using namespace vkfn;

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

// Requesting a layer the loader does not know fails vkCreateInstance with a bare
// VK_ERROR_LAYER_NOT_PRESENT; asking first lets the message name the package to install.
bool has_layer(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

bool has_instance_extension(const char* layer, const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceExtensionProperties(layer, &count, nullptr);
  std::vector<VkExtensionProperties> exts(count);
  vkEnumerateInstanceExtensionProperties(layer, &count, exts.data());
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// Vulkan 1.2: the version lavapipe 22.3 and every current GPU driver offer, and the one our
// shaders are compiled for (glslang --target-env vulkan1.2).
VkInstance make_instance(const std::vector<const char*>& layers,
                         const std::vector<const char*>& extensions, const void* next) {
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "pvn3d";
  app.pEngineName = "pvn3d-vk";
  app.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  info.pNext = next;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&info, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) {
    throw VulkanError(r,
                      "vkCreateInstance failed: VK_ERROR_INCOMPATIBLE_DRIVER: no Vulkan 1.2 "
                      "driver is installed. Install mesa-vulkan-drivers (lavapipe) or your GPU "
                      "vendor's driver");
  }
  vk_check(r, "vkCreateInstance");
  return instance;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  uint32_t count = 0;
  PVN3D_VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  if (count > 0) PVN3D_VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  devices.resize(count);
  return devices;
}

}  // namespace

ContextOptions ContextOptions::from_environment() {
  ContextOptions o;
  o.validation = env("PVN3D_VALIDATION") == "1";
  o.device = env("PVN3D_DEVICE");
  const std::string keep = env("PVN3D_KEEP_DRIVERS_LOADED");
  o.keep_drivers_loaded = keep.empty() ? leak_checked_build() : keep == "1";
  for (const auto& [family, variable] :
       {std::pair{"gemm", "PVN3D_GEMM"}, std::pair{"conv2d", "PVN3D_CONV2D"},
        std::pair{"conv", "PVN3D_CONV"}, std::pair{"fps", "PVN3D_FPS"}}) {
    const std::string value = env(variable);
    if (!value.empty()) o.variant_overrides[family] = value;
  }
  o.pipeline_cache_dir = pvn3d::pipeline_cache_dir(env("PVN3D_PIPELINE_CACHE_DIR"),
                                                   env("XDG_CACHE_HOME"), env("HOME"));
  o.autotune = env("PVN3D_AUTOTUNE") == "1";
  return o;
}

// A throwaway instance without validation: listing devices must work where the validation layer
// is not installed, and must not depend on a Context's options.
std::vector<DeviceInfo> list_devices() {
  load_loader();
  const DriverPinner pinner;
  VkInstance instance = make_instance({}, {}, nullptr);
  std::vector<DeviceInfo> infos;
  try {
    load_instance_functions(instance);
    auto devices = physical_devices(instance);
    if (ContextOptions::from_environment().keep_drivers_loaded) pinner.pin_new();
    for (uint32_t i = 0; i < devices.size(); ++i)
      infos.push_back(query_device_info(devices[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return infos;
}

Context::Context(const ContextOptions& options) {
  load_loader();
  print_validation_ = options.print_validation;
  variant_overrides_ = options.variant_overrides;
  const DriverPinner pinner;
  try {
    create_instance(options);
    create_device(options);
    // After device creation: by then the loader has opened every driver and layer it will.
    if (options.keep_drivers_loaded) pinner.pin_new();
    pipelines_ = std::make_unique<PipelineCache>(
        *this, options.pipeline_cache_dir.empty()
                   ? std::filesystem::path()
                   : options.pipeline_cache_dir / pipeline_cache_file_name(info_));
    if (options.autotune)
      tuner_ = std::make_unique<VariantTuner>(
          info_, options.pipeline_cache_dir.empty()
                     ? std::filesystem::path()
                     : options.pipeline_cache_dir / variant_tuner_file_name(info_));
  } catch (...) {
    tuner_.reset();
    pipelines_.reset();
    if (device_) vkDestroyDevice(device_, nullptr);
    if (messenger_) destroy_messenger_(instance_, messenger_, nullptr);
    if (instance_) vkDestroyInstance(instance_, nullptr);
    throw;
  }
}

Context::Context(const ExternalDevice& device, const ContextOptions& options) {
  load_loader();
  owns_device_ = false;
  print_validation_ = options.print_validation;
  variant_overrides_ = options.variant_overrides;
  if (device.queue_mutex) queue_mutex_ = device.queue_mutex;
  adopt_device(device, options);
  pipelines_ = std::make_unique<PipelineCache>(*this);
  if (options.autotune) tuner_ = std::make_unique<VariantTuner>(info_, std::filesystem::path());
}

Context::~Context() {
  tuner_.reset();
  pipelines_.reset();
  if (!owns_device_) return;  // the application's: its work and its objects are its own
  // Work still in flight (a plan destroyed after a timeout) must finish before its buffers go.
  if (device_) vkDeviceWaitIdle(device_);
  if (device_) vkDestroyDevice(device_, nullptr);
  if (messenger_) destroy_messenger_(instance_, messenger_, nullptr);
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

// The application's instance and device: checked (Vulkan 1.2, the queue can run compute), never
// created or destroyed here.
void Context::adopt_device(const ExternalDevice& ext, const ContextOptions& options) {
  auto missing = [](const char* what) {
    return Error(std::string("the application's Vulkan device: ") + what + " is VK_NULL_HANDLE");
  };
  if (!ext.instance) throw missing("instance");
  if (!ext.physical_device) throw missing("physical_device");
  if (!ext.device) throw missing("device");
  instance_ = ext.instance;
  load_instance_functions(instance_);
  auto devices = physical_devices(instance_);
  auto found = std::find(devices.begin(), devices.end(), ext.physical_device);
  if (found == devices.end())
    throw Error("the application's Vulkan device: physical_device is not one of its instance's " +
                std::to_string(devices.size()) + " physical devices");
  physical_device_ = ext.physical_device;
  info_ = query_device_info(physical_device_, static_cast<uint32_t>(found - devices.begin()));
  if (info_.api_version < VK_API_VERSION_1_2)
    throw Error("the application's Vulkan device '" + info_.name + "' offers Vulkan " +
                api_version_string(info_.api_version) + ", pvn3d needs 1.2");
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &count, families.data());
  if (ext.queue_family >= count)
    throw Error("the application's queue family " + std::to_string(ext.queue_family) +
                " does not exist: device '" + info_.name + "' has " + std::to_string(count));
  const VkQueueFamilyProperties& family = families[ext.queue_family];
  if (!(family.queueFlags & VK_QUEUE_COMPUTE_BIT))
    throw Error("the application's queue family " + std::to_string(ext.queue_family) +
                " of device '" + info_.name + "' cannot run compute shaders");
  if (ext.queue_index >= family.queueCount)
    throw Error("the application's queue index " + std::to_string(ext.queue_index) +
                " is outside queue family " + std::to_string(ext.queue_family) + " (" +
                std::to_string(family.queueCount) + " queues)");
  if (ext.push_descriptors && !info_.has_push_descriptor)
    throw Error("the application says VK_KHR_push_descriptor is enabled, but device '" +
                info_.name + "' does not offer it");
  // Which optional features the application enabled is not known: the variants that need them
  // are not offered on its device.
  info_.features = DeviceFeatures{};
  queue_family_ = ext.queue_family;
  info_.compute_queue_family = static_cast<int>(ext.queue_family);
  info_.timestamp_valid_bits = family.timestampValidBits;
  device_ = ext.device;
  vkGetPhysicalDeviceMemoryProperties(physical_device_, &memory_);
  memory_limit_ =
      options.device_memory_limit ? options.device_memory_limit : info_.device_local_bytes;
  use_push_descriptors_ = options.push_descriptors && ext.push_descriptors;
  if (!use_push_descriptors_) info_.limits.max_push_descriptors = 0;
  vkGetDeviceQueue(device_, queue_family_, ext.queue_index, &queue_);
  if (use_push_descriptors_) load_push_descriptor_fn();
}

void Context::load_push_descriptor_fn() {
  push_descriptor_fn_ = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
      vkGetDeviceProcAddr(device_, "vkCmdPushDescriptorSetKHR"));
  if (push_descriptor_fn_ == nullptr)
    throw Error("VK_KHR_push_descriptor is enabled but vkCmdPushDescriptorSetKHR is missing");
}

void Context::create_instance(const ContextOptions& options) {
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  VkDebugUtilsMessengerCreateInfoEXT messenger_info{};
  VkValidationFeaturesEXT features{};
  VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  const void* next = nullptr;

  validation_ = options.validation;
  if (validation_) {
    if (!has_layer(kValidationLayer)) {
      throw Error(
          "validation was requested (PVN3D_VALIDATION=1 or a test) but the layer "
          "VK_LAYER_KHRONOS_validation is not installed: install vulkan-validationlayers");
    }
    if (!has_instance_extension(kValidationLayer, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) &&
        !has_instance_extension(nullptr, VK_EXT_DEBUG_UTILS_EXTENSION_NAME)) {
      throw Error(
          "validation needs VK_EXT_debug_utils, which neither the loader nor the layer has");
    }
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

    messenger_info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
    messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                     VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = &Context::on_message;
    messenger_info.pUserData = this;
    // Chained into instance creation too, so messages from vkCreateInstance are caught.
    // Warnings count as failures in tests: the layer's warnings (best practices, sync hazards)
    // are the bugs lavapipe forgives and a GPU does not.
    next = &messenger_info;
    if (options.sync_validation &&
        has_instance_extension(kValidationLayer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
      extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
      features.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT;
      features.enabledValidationFeatureCount = 1;
      features.pEnabledValidationFeatures = &sync;
      features.pNext = &messenger_info;
      next = &features;
    }
  }

  instance_ = make_instance(layers, extensions, next);
  load_instance_functions(instance_);

  if (validation_) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    destroy_messenger_ = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (create == nullptr || destroy_messenger_ == nullptr)
      throw Error("VK_EXT_debug_utils is enabled but its functions are missing");
    PVN3D_VK_CHECK(create(instance_, &messenger_info, nullptr, &messenger_));
  }
}

void Context::create_device(const ContextOptions& options) {
  auto devices = physical_devices(instance_);
  std::vector<DeviceInfo> infos;
  for (uint32_t i = 0; i < devices.size(); ++i)
    infos.push_back(query_device_info(devices[i], i));
  std::string selector = options.device.empty() ? env("PVN3D_DEVICE") : options.device;
  uint32_t chosen = select_device(infos, selector,
                                  options.device.empty() ? "PVN3D_DEVICE" : options.device_origin);
  physical_device_ = devices[chosen];
  info_ = infos[chosen];
  queue_family_ = static_cast<uint32_t>(info_.compute_queue_family);
  vkGetPhysicalDeviceMemoryProperties(physical_device_, &memory_);
  memory_limit_ =
      options.device_memory_limit ? options.device_memory_limit : info_.device_local_bytes;

  // Push descriptors spare a descriptor pool and a set per dispatch; the pool path stays for
  // devices without VK_KHR_push_descriptor (and is tested on lavapipe with the option off).
  use_push_descriptors_ = options.push_descriptors && info_.has_push_descriptor;
  std::vector<const char*> extensions;
  if (use_push_descriptors_) extensions.push_back(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  if (!use_push_descriptors_) info_.limits.max_push_descriptors = 0;

  float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{};
  queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queue.queueFamilyIndex = queue_family_;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;

  // VK_NV_cooperative_matrix (gemm_coopmat) with what its shader needs: fp16 arithmetic and the
  // Vulkan memory model (GL_KHR_memory_scope_semantics), whose device scope must be enabled with it
  // or every shader with device-scope barriers becomes invalid (VUID-RuntimeSpirv-
  // vulkanMemoryModel-06265). Enabled only where the device has all of it; otherwise none of these
  // features is enabled and info_.features says so, so the variant is not offered.
  DeviceFeatures& features = info_.features;
  const bool coopmat = features.cooperative_matrix_nv && features.shader_float16 &&
                       features.vulkan_memory_model && features.vulkan_memory_model_device_scope;
  if (!coopmat) features = DeviceFeatures{};
  VkPhysicalDeviceCooperativeMatrixFeaturesNV coopmat_features{};
  coopmat_features.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_COOPERATIVE_MATRIX_FEATURES_NV;
  coopmat_features.cooperativeMatrix = VK_TRUE;
  VkPhysicalDeviceVulkan12Features v12{};
  v12.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES;
  if (coopmat) {
    v12.shaderFloat16 = VK_TRUE;
    v12.vulkanMemoryModel = VK_TRUE;
    v12.vulkanMemoryModelDeviceScope = VK_TRUE;
    v12.pNext = &coopmat_features;
    extensions.push_back(VK_NV_COOPERATIVE_MATRIX_EXTENSION_NAME);
  }
  // fp16 plans store activations and weights as float16_t (shaders/include/precision.glsl):
  // 16-bit storage is enabled wherever the device has it, so a plan's precision needs no new
  // device.
  VkPhysicalDeviceVulkan11Features v11{};
  v11.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES;
  v11.storageBuffer16BitAccess = info_.storage_buffer_16bit ? VK_TRUE : VK_FALSE;
  v11.pNext = &v12;

  VkDeviceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  info.pNext = &v11;
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue;
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  PVN3D_VK_CHECK(vkCreateDevice(physical_device_, &info, nullptr, &device_));
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
  if (use_push_descriptors_) load_push_descriptor_fn();
}

uint32_t Context::memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                              VkMemoryPropertyFlags preferred) const {
  int fallback = -1;
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (fallback < 0) fallback = static_cast<int>(i);
  }
  if (fallback < 0)
    throw Error("device '" + info_.name + "' has no memory type with the required properties 0x" +
                std::to_string(required));
  return static_cast<uint32_t>(fallback);
}

VkMemoryPropertyFlags Context::memory_type_flags(uint32_t index) const {
  return memory_.memoryTypes[index].propertyFlags;
}

bool Context::format_supports(VkFormat format, VkFormatFeatureFlags buffer_features) const {
  VkFormatProperties props{};
  vkGetPhysicalDeviceFormatProperties(physical_device_, format, &props);
  return (props.bufferFeatures & buffer_features) == buffer_features;
}

void Context::submit(const VkSubmitInfo& batch, VkFence fence) const {
  // The fence is the caller's own; only vkQueueSubmit on the shared VkQueue must be externally
  // synchronised. Waits happen outside the lock, so plans sharing this context overlap.
  PVN3D_VK_CHECK(vkResetFences(device_, 1, &fence));
  std::lock_guard<std::mutex> lock(*queue_mutex_);
  PVN3D_VK_CHECK(vkQueueSubmit(queue_, 1, &batch, fence));
}

void Context::wait(VkFence fence, uint64_t timeout_ns) const {
  VkResult r = vkWaitForFences(device_, 1, &fence, VK_TRUE, timeout_ns);
  if (r == VK_TIMEOUT) {
    throw VulkanError(r, "vkWaitForFences timed out after " + std::to_string(timeout_ns / 1000000) +
                             " ms: the device did not finish the work in time");
  }
  vk_check(r, "vkWaitForFences");
}

bool Context::signalled(VkFence fence) const {
  VkResult r = vkGetFenceStatus(device_, fence);
  if (r == VK_NOT_READY) return false;
  vk_check(r, "vkGetFenceStatus");
  return true;
}

void Context::submit_and_wait(VkCommandBuffer cmd, VkFence fence, uint64_t timeout_ns) const {
  VkSubmitInfo batch{};
  batch.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  batch.commandBufferCount = 1;
  batch.pCommandBuffers = &cmd;
  submit(batch, fence);
  wait(fence, timeout_ns);
}

std::string Context::variant_override(const std::string& family) const {
  auto it = variant_overrides_.find(family);
  return it == variant_overrides_.end() ? std::string() : it->second;
}

std::vector<std::string> Context::validation_messages() const {
  std::lock_guard<std::mutex> lock(message_mutex_);
  return messages_;
}

void Context::clear_validation_messages() {
  std::lock_guard<std::mutex> lock(message_mutex_);
  messages_.clear();
  message_count_ = 0;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* user) {
  auto* self = static_cast<Context*>(user);
  std::string text = std::string(severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT
                                     ? "validation error: "
                                     : "validation warning: ") +
                     (data && data->pMessage ? data->pMessage : "(no message)");
  {
    std::lock_guard<std::mutex> lock(self->message_mutex_);
    self->messages_.push_back(text);
    self->message_count_ = self->messages_.size();
  }
  if (self->print_validation_) std::cerr << "pvn3d: " << text << "\n";
  return VK_FALSE;  // never abort the call: we report, the caller decides
}

}  // namespace pvn3d
