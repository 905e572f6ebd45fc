// The application's own Vulkan (include/pvn3d/vulkan_interop.h): estimators on its device, frames
// from its VkBuffers.
// The runtime's headers come first: they include <vulkan/vulkan.h> without prototypes (pvn3d
// calls Vulkan through the loader it opens, runtime/vulkan_api.h).
#include "host/estimator/device_handle.h"
#include "host/estimator/estimator_impl.h"
#include "host/estimator/frame_layouts.h"
#include "pvn3d/vulkan_interop.h"

#include <cstring>
#include <stdexcept>

namespace pvn3d {

VulkanRequirements vulkan_requirements() {
  VulkanRequirements r;
  r.optional_device_extensions = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
  return r;
}

Device open_vulkan_device(const VulkanDevice& d) {
  ExternalDevice ext;
  ext.instance = d.instance;
  ext.physical_device = d.physical_device;
  ext.device = d.device;
  ext.queue_family = d.queue_family;
  ext.queue_index = d.queue_index;
  ext.queue_mutex = d.queue_mutex;
  for (const char* name : d.enabled_device_extensions)
    if (name && std::strcmp(name, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME) == 0)
      ext.push_descriptors = true;
  ContextOptions options = ContextOptions::from_environment();
  options.device_memory_limit = d.memory_limit_bytes;
  return device_from_context(std::make_shared<Context>(ext, options));
}

Ticket PoseEstimator::submit(const VulkanFrame& f) {
  Impl& e = impl();
  return e.guarded([&] {
    if (e.options.labels_from_frame)
      throw std::invalid_argument(
          "EstimatorOptions::labels_from_frame takes host frames (Frame::labels), not a "
          "VulkanFrame");
    if (!f.color.buffer) throw std::invalid_argument("VulkanFrame::color.buffer is VK_NULL_HANDLE");
    if (!f.depth.buffer) throw std::invalid_argument("VulkanFrame::depth.buffer is VK_NULL_HANDLE");
    for (const auto& [list, what] : {std::pair{&f.wait, "wait"}, std::pair{&f.signal, "signal"}})
      for (const VulkanSemaphore& s : *list)
        if (!s.semaphore)
          throw std::invalid_argument(std::string("VulkanFrame::") + what +
                                      " holds a VK_NULL_HANDLE semaphore");
    const kernels::FrameLayout color =
        color_layout(f.color.width, f.color.height, f.color.format, f.color.row_stride);
    const kernels::FrameLayout depth =
        depth_layout(f.depth.width, f.depth.height, f.depth.type, f.depth.row_stride);
    const int s = e.begin_frame(color, depth, f.camera, f.depth_scale);
    const StreamSource streams[] = {{e.pre->color_frame_input(), f.color.buffer, f.color.offset,
                                     static_cast<VkDeviceSize>(color.bytes())},
                                    {e.pre->depth_frame_input(), f.depth.buffer, f.depth.offset,
                                     static_cast<VkDeviceSize>(depth.bytes())}};
    SubmitSync sync;
    for (const VulkanSemaphore& w : f.wait)
      sync.wait.push_back({w.semaphore, w.value, w.stage});
    for (const VulkanSemaphore& g : f.signal)
      sync.signal.push_back({g.semaphore, g.value, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT});
    return e.submit_slot(s, streams, sync);
  });
}

}  // namespace pvn3d
