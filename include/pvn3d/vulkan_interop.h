// Estimators on the application's own Vulkan device, fed frames the application's own pipeline
// wrote into its VkBuffers, without a trip through host memory. Only apps that use Vulkan
// themselves include this header (it includes <vulkan/vulkan.h>).
//
//   pvn3d::VulkanRequirements need = pvn3d::vulkan_requirements();   // enable these, then:
//   pvn3d::Device device = pvn3d::open_vulkan_device({instance, gpu, vk_device, family, 0});
//   pvn3d::PoseEstimator estimator("model.pvn3d", {}, device);
//   pvn3d::VulkanFrame f;
//   f.color = {rgba_buffer, 0, 1920, 1440, pvn3d::ColorFormat::kRgba8, 1920 * 4};
//   f.depth = {depth_buffer, 0, 1920, 1440, pvn3d::DepthType::kU16, 1920 * 2};
//   f.camera = {fx, fy, cx, cy};
//   f.depth_scale = 1000;
//   f.wait = {{frame_ready, 0, VK_PIPELINE_STAGE_TRANSFER_BIT}};   // signalled by your submission
//   f.signal = {{frame_consumed}};                                 // your buffers are free again
//   pvn3d::FrameResult r = estimator.wait(estimator.submit(f));
//
// The rules:
// - The instance and device must come from the system's Vulkan loader (libvulkan.so.1), which
//   pvn3d opens itself, and be created for Vulkan 1.2 (VkApplicationInfo::apiVersion) with what
//   vulkan_requirements() lists. pvn3d never destroys them: destroy every estimator and Device on
//   them first. Validation layers and debug messengers are the application's to set up.
// - pvn3d submits to the queue you name from the thread that calls submit() / estimate() /
//   wait(). A VkQueue must not be used by two threads at once: if your application submits to the
//   same queue from other threads, pass a queue_mutex and hold it around your own vkQueueSubmit.
// - A frame's buffers must have been created with VK_BUFFER_USAGE_TRANSFER_SRC_BIT and be owned
//   by the named queue's family (VK_SHARING_MODE_CONCURRENT, or a queue family ownership transfer
//   of yours), and offset + the frame's bytes must lie within each buffer. pvn3d copies them on
//   the device into its own memory right after the wait semaphores; once the signal semaphores
//   are signalled (the whole frame is done), the buffers may be written again.
// - The colour and depth layouts and sizes follow ColorImage and DepthImage
//   (include/pvn3d/pose_estimator.h); frames of any size are brought to the model's.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <mutex>
#include <vector>

#include "pvn3d/pose_estimator.h"

namespace pvn3d {

// What an application's instance and device must provide for estimators to run on them.
struct VulkanRequirements {
  uint32_t api_version = VK_API_VERSION_1_2;     // at least, for instance and device
  std::vector<const char*> instance_extensions;  // to enable on the instance (none today)
  std::vector<const char*> device_extensions;    // to enable on the device (none today)
  // Used when enabled (VulkanDevice::enabled_device_extensions): VK_KHR_push_descriptor saves a
  // descriptor set per dispatch; without it pvn3d uses descriptor pools.
  std::vector<const char*> optional_device_extensions;
  VkPhysicalDeviceFeatures features{};              // core features to enable (none today)
  VkQueueFlags queue_flags = VK_QUEUE_COMPUTE_BIT;  // the queue family must have these
};

PVN3D_API VulkanRequirements vulkan_requirements();

// The application's Vulkan objects an estimator runs on.
struct VulkanDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  uint32_t queue_index = 0;
  // The device extensions the application enabled (names; others are not used).
  std::vector<const char*> enabled_device_extensions;
  // Held around pvn3d's vkQueueSubmit calls when not null (see the rules above).
  std::mutex* queue_mutex = nullptr;
  // Device memory the estimators on it may use, in bytes; 0: the device-local heaps' size.
  uint64_t memory_limit_bytes = 0;
};

// Throws pvn3d::Error naming what does not fit: a null handle, a physical device not of the
// instance, a queue family without compute, a queue index out of range, Vulkan older than 1.2.
PVN3D_API Device open_vulkan_device(const VulkanDevice& device);

// A semaphore the frame's submission waits for (before `stage`) or signals. `value`: the value
// to wait for or to signal on a timeline semaphore; 0 for a binary semaphore.
struct VulkanSemaphore {
  VkSemaphore semaphore = VK_NULL_HANDLE;
  uint64_t value = 0;
  VkPipelineStageFlags stage = VK_PIPELINE_STAGE_TRANSFER_BIT;  // waits only
};

struct VulkanColorBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  int width = 0, height = 0;
  ColorFormat format = ColorFormat::kRgba8;
  size_t row_stride = 0;  // bytes; 0: packed rows
};

struct VulkanDepthBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  int width = 0, height = 0;
  DepthType type = DepthType::kU16;
  size_t row_stride = 0;  // bytes; 0: packed rows
};

// A frame in the application's VkBuffers, for PoseEstimator::submit(const VulkanFrame&).
struct VulkanFrame {
  VulkanColorBuffer color;
  VulkanDepthBuffer depth;
  CameraIntrinsics camera;
  float depth_scale = 0;  // depth units per metre, as for Frame
  std::vector<VulkanSemaphore> wait, signal;
};

}  // namespace pvn3d
