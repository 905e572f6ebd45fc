// Context: one Vulkan instance, one chosen device and its compute queue. Everything else (buffers,
// pipelines, plans) is made from a Context and must not outlive it. Destroy it before the process
// exits, not from a static destructor: by then the validation layer's statics are gone.
//
// A Context either makes its own instance and device, or uses an application's (ExternalDevice):
// then it owns neither, never destroys them and leaves the validation layers to the application.
#pragma once

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "runtime/device_info.h"
#include "runtime/vulkan_api.h"

namespace pvn3d {

class PipelineCache;
class VariantTuner;

struct ContextOptions {
  // Enable VK_LAYER_KHRONOS_validation and record its messages (see validation_messages()).
  // Default: on when the environment has PVN3D_VALIDATION=1.
  bool validation = false;
  // With validation: also run synchronization validation (catches missing barriers).
  bool sync_validation = true;
  // Index or name substring; empty means the environment's PVN3D_DEVICE, else the best device.
  std::string device;
  // Where `device` came from, as errors name it ("EstimatorOptions::device", "--device").
  std::string device_origin = "PVN3D_DEVICE";
  // Use VK_KHR_push_descriptor where the device has it. Off forces the descriptor-pool path
  // (tests run both).
  bool push_descriptors = true;
  // Print validation messages to stderr as they arrive.
  bool print_validation = true;
  // Device memory pvn3d may allocate on this context, in bytes; 0: the device-local heaps' size.
  // A plan that would need more is refused before it allocates anything.
  uint64_t device_memory_limit = 0;
  // Keep the drivers and layers this context's instance loaded mapped until the process exits
  // (runtime/driver_pinning.h), so that a leak checker can attribute what they still hold.
  // Default: on in AddressSanitizer/LeakSanitizer builds, or with PVN3D_KEEP_DRIVERS_LOADED=1
  // (for valgrind); the loader's own behaviour otherwise.
  bool keep_drivers_loaded = false;
  // Shader variant or algorithm forced per op family, for experiments and benches: "gemm" ->
  // "texel" | "tiled", "conv2d" -> "texel" | "tiled", "conv" -> a convolution algorithm (see
  // kernels/conv2d.h). Each op family reads its own entry and names an unknown value.
  std::map<std::string, std::string> variant_overrides;
  // Folder of the driver's pipeline cache file (runtime/pipeline_cache_file.h), loaded at
  // creation and saved when the Context is destroyed; empty: the cache lives in memory only.
  std::filesystem::path pipeline_cache_dir;
  // Choose shader variants by timing them on this device at plan creation (runtime/
  // variant_tuner.h); the choices are kept in pipeline_cache_dir beside the pipeline cache. Off:
  // each op's fixed rule (which suits the machines it was measured on). Default: on with
  // PVN3D_AUTOTUNE=1. A variant forced in variant_overrides is never tuned.
  bool autotune = false;

  // Options with the environment applied (PVN3D_VALIDATION, PVN3D_DEVICE,
  // PVN3D_KEEP_DRIVERS_LOADED; PVN3D_GEMM, PVN3D_CONV2D, PVN3D_CONV and PVN3D_FPS into
  // variant_overrides; pipeline_cache_dir from PVN3D_PIPELINE_CACHE_DIR, XDG_CACHE_HOME or HOME;
  // PVN3D_AUTOTUNE).
  // The environment is read here and nowhere else.
  static ContextOptions from_environment();
};

// An application's own Vulkan objects (include/pvn3d/vulkan_interop.h). The instance and device
// must have been created through the loader pvn3d opens (libvulkan.so.1), for Vulkan 1.2.
struct ExternalDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;  // must support compute
  uint32_t queue_index = 0;
  // VK_KHR_push_descriptor is enabled on the device (descriptor pools are used otherwise).
  bool push_descriptors = false;
  // Held around every vkQueueSubmit to the queue, for applications that submit to the same
  // queue from other threads; nullptr: the Context's own mutex.
  std::mutex* queue_mutex = nullptr;
};

// Enumerates the devices through a temporary instance (no validation).
std::vector<DeviceInfo> list_devices();

class Context {
 public:
  explicit Context(const ContextOptions& options = ContextOptions::from_environment());
  // On the application's device. Of `options`, only device_memory_limit, push_descriptors,
  // variant_overrides, autotune (choices in memory only) and print_validation apply; validation
  // is the application's.
  Context(const ExternalDevice& device, const ContextOptions& options);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  const DeviceInfo& info() const { return info_; }
  const DeviceLimits& limits() const { return info_.limits; }
  bool uses_push_descriptors() const { return use_push_descriptors_; }
  bool validation_enabled() const { return validation_; }
  // ContextOptions::variant_overrides for `family`; empty when none is set.
  std::string variant_override(const std::string& family) const;
  PFN_vkCmdPushDescriptorSetKHR push_descriptor_fn() const { return push_descriptor_fn_; }

  // Memory type index with all of `required`, preferring `preferred`; throws when none fits.
  uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                       VkMemoryPropertyFlags preferred) const;
  VkMemoryPropertyFlags memory_type_flags(uint32_t index) const;
  bool format_supports(VkFormat format, VkFormatFeatureFlags buffer_features) const;

  // Whether this Context made (and destroys) its instance and device.
  bool owns_device() const { return owns_device_; }

  // Submits one batch that signals `fence` (the caller's, reset here). Thread-safe: only the
  // vkQueueSubmit itself is serialised (the queue must be externally synchronised), so plans on
  // several threads sharing this Context run concurrently.
  void submit(const VkSubmitInfo& batch, VkFence fence) const;
  // Waits for `fence`; throws VulkanError on device loss or, with VK_TIMEOUT, when the device
  // takes longer than `timeout_ns`. Nothing is locked while waiting.
  void wait(VkFence fence, uint64_t timeout_ns) const;
  // Whether `fence` is signalled (never blocks); throws on device loss.
  bool signalled(VkFence fence) const;
  // submit() of one command buffer, then wait().
  void submit_and_wait(VkCommandBuffer cmd, VkFence fence, uint64_t timeout_ns) const;

  PipelineCache& pipelines() const { return *pipelines_; }
  // The variant tuner when ContextOptions::autotune is on, else nullptr.
  VariantTuner* tuner() const { return tuner_.get(); }

  // Device memory accounting: every Buffer adds its allocation here while it lives.
  uint64_t device_memory_limit() const { return memory_limit_; }
  uint64_t device_memory_in_use() const { return memory_in_use_.load(); }
  void note_allocation(int64_t bytes) const { memory_in_use_ += static_cast<uint64_t>(bytes); }

  // Validation messages (warnings and errors) received so far.
  std::vector<std::string> validation_messages() const;
  size_t validation_message_count() const { return message_count_.load(); }
  void clear_validation_messages();

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* user);
  void create_instance(const ContextOptions& options);
  void create_device(const ContextOptions& options);
  void adopt_device(const ExternalDevice& device, const ContextOptions& options);
  void load_push_descriptor_fn();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger_ = nullptr;
  VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  DeviceInfo info_;
  VkPhysicalDeviceMemoryProperties memory_{};
  bool owns_device_ = true;
  bool validation_ = false;
  bool print_validation_ = true;
  bool use_push_descriptors_ = false;
  std::map<std::string, std::string> variant_overrides_;
  PFN_vkCmdPushDescriptorSetKHR push_descriptor_fn_ = nullptr;
  std::unique_ptr<PipelineCache> pipelines_;
  std::unique_ptr<VariantTuner> tuner_;

  uint64_t memory_limit_ = 0;
  mutable std::atomic<uint64_t> memory_in_use_{0};
  mutable std::mutex submit_mutex_;
  std::mutex* queue_mutex_ = &submit_mutex_;  // the application's, for an ExternalDevice
  mutable std::mutex message_mutex_;
  std::vector<std::string> messages_;
  std::atomic<size_t> message_count_{0};
};

}  // namespace pvn3d
