// Estimators on the application's own Vulkan (include/pvn3d/vulkan_interop.h): the test is the
// application. It creates its own instance (with the validation layer and a messenger of its
// own that fails the test on any message), device and buffers, writes the committed tiny frame
// into a device buffer with a compute dispatch of its own (tests/shaders/copy_words.comp) that
// signals a semaphore, and hands that buffer to the estimator, which waits for the semaphore and
// signals another when it is done. The poses must be exactly those of the same frame given from
// host memory. Then the checks open_vulkan_device makes of the application's handles.
#include "runtime/vulkan_api.h"  // first: <vulkan/vulkan.h> without prototypes (vkfn:: instead)

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "pvn3d/vulkan_interop.h"
#include "runtime/context.h"
#include "runtime/driver_pinning.h"
#include "tests/copy_words_spv.h"
#include "tests/support/device_test.h"
#include "tests/support/error_of.h"
#include "tests/support/estimator_fixture.h"

namespace pvn3d::test {
namespace {

using namespace pvn3d::vkfn;

void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS)
    throw std::runtime_error(std::string(what) + " failed: " + std::to_string(r));
}

template <typename F>
F proc(VkInstance instance, const char* name) {
  auto f = reinterpret_cast<F>(vkGetInstanceProcAddr(instance, name));
  if (!f) throw std::runtime_error(std::string(name) + " is missing");
  return f;
}

VkBool32 VKAPI_PTR on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                              VkDebugUtilsMessageTypeFlagsEXT,
                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  static_cast<std::vector<std::string>*>(user)->push_back(data->pMessage);
  return VK_FALSE;
}

// The application: instance, messenger, device, queue.
class App {
 public:
  App() {
    load_loader();
    // As a Context does in leak-checked builds (runtime/driver_pinning.h): the drivers this
    // instance loads stay mapped, so that their never-freed globals are not reported as leaks.
    const DriverPinner pinner;
    VkApplicationInfo app{};
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.pApplicationName = "pvn3d external device test";
    app.apiVersion = vulkan_requirements().api_version;
    std::vector<const char*> layers, extensions;
    if (validation_enabled()) {
      layers.push_back("VK_LAYER_KHRONOS_validation");
      extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkInstanceCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    info.pApplicationInfo = &app;
    info.enabledLayerCount = static_cast<uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    check(vkCreateInstance(&info, nullptr, &instance), "vkCreateInstance");
    load_instance_functions(instance);
    if (validation_enabled()) {
      VkDebugUtilsMessengerCreateInfoEXT m{};
      m.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
      m.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      m.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
      m.pfnUserCallback = &on_message;
      m.pUserData = &messages;
      check(proc<PFN_vkCreateDebugUtilsMessengerEXT>(instance, "vkCreateDebugUtilsMessengerEXT")(
                instance, &m, nullptr, &messenger),
            "vkCreateDebugUtilsMessengerEXT");
    }
    uint32_t count = 1;
    VkResult r = vkEnumeratePhysicalDevices(instance, &count, &gpu);
    if (r != VK_SUCCESS && r != VK_INCOMPLETE) check(r, "vkEnumeratePhysicalDevices");
    if (count == 0) throw std::runtime_error("no Vulkan device");
    vkGetPhysicalDeviceQueueFamilyProperties(gpu, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(gpu, &count, families.data());
    while (family < count && !(families[family].queueFlags & vulkan_requirements().queue_flags))
      ++family;
    const float priority = 1;
    VkDeviceQueueCreateInfo queue{};
    queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    queue.queueFamilyIndex = family;
    queue.queueCount = 1;
    queue.pQueuePriorities = &priority;
    VkDeviceCreateInfo dev{};
    dev.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    dev.queueCreateInfoCount = 1;
    dev.pQueueCreateInfos = &queue;
    const VkPhysicalDeviceFeatures features = vulkan_requirements().features;
    dev.pEnabledFeatures = &features;
    check(vkCreateDevice(gpu, &dev, nullptr, &device), "vkCreateDevice");
    vkGetDeviceQueue(device, family, 0, &queue_handle);
    if (ContextOptions::from_environment().keep_drivers_loaded) pinner.pin_new();
    create_semaphore_ = proc<PFN_vkCreateSemaphore>(instance, "vkCreateSemaphore");
    destroy_semaphore_ = proc<PFN_vkDestroySemaphore>(instance, "vkDestroySemaphore");
  }
  ~App() {
    if (device) vkDestroyDevice(device, nullptr);
    if (messenger)
      proc<PFN_vkDestroyDebugUtilsMessengerEXT>(instance, "vkDestroyDebugUtilsMessengerEXT")(
          instance, messenger, nullptr);
    if (instance) vkDestroyInstance(instance, nullptr);
  }

  VulkanDevice vulkan_device() const { return {instance, gpu, device, family, 0, {}, nullptr, 0}; }

  VkSemaphore semaphore() {
    VkSemaphoreCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
    VkSemaphore s = VK_NULL_HANDLE;
    check(create_semaphore_(device, &info, nullptr, &s), "vkCreateSemaphore");
    return s;
  }
  void destroy(VkSemaphore s) { destroy_semaphore_(device, s, nullptr); }

  // A buffer with its own memory (host-visible and coherent when `host`).
  struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
  };
  Buffer buffer(VkDeviceSize bytes, VkBufferUsageFlags usage, bool host) {
    Buffer b;
    VkBufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.size = bytes;
    info.usage = usage;
    check(vkCreateBuffer(device, &info, nullptr, &b.buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, b.buffer, &req);
    VkPhysicalDeviceMemoryProperties props;
    vkGetPhysicalDeviceMemoryProperties(gpu, &props);
    const VkMemoryPropertyFlags want =
        host ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
             : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    uint32_t type = 0;
    while (type < props.memoryTypeCount &&
           !((req.memoryTypeBits & (1u << type)) &&
             (props.memoryTypes[type].propertyFlags & want) == want))
      ++type;
    VkMemoryAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    check(vkAllocateMemory(device, &alloc, nullptr, &b.memory), "vkAllocateMemory");
    check(vkBindBufferMemory(device, b.buffer, b.memory, 0), "vkBindBufferMemory");
    if (host) check(vkMapMemory(device, b.memory, 0, bytes, 0, &b.mapped), "vkMapMemory");
    return b;
  }
  void destroy(Buffer& b) {
    vkDestroyBuffer(device, b.buffer, nullptr);
    vkFreeMemory(device, b.memory, nullptr);
  }

  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice gpu = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkQueue queue_handle = VK_NULL_HANDLE;
  std::vector<std::string> messages;

 private:
  PFN_vkCreateSemaphore create_semaphore_ = nullptr;
  PFN_vkDestroySemaphore destroy_semaphore_ = nullptr;
};

// The application's compute pass: `words` words from `source` into `frame`, signalling `done`.
class CopyPass {
 public:
  CopyPass(App& app, VkBuffer source, VkBuffer frame, uint32_t words) : app_(app) {
    VkDescriptorSetLayoutBinding bindings[2] = {};
    for (uint32_t i = 0; i < 2; ++i) {
      bindings[i].binding = i;
      bindings[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      bindings[i].descriptorCount = 1;
      bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo set_info{};
    set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    set_info.bindingCount = 2;
    set_info.pBindings = bindings;
    check(vkCreateDescriptorSetLayout(app.device, &set_info, nullptr, &set_layout_), "set layout");
    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, 4};
    VkPipelineLayoutCreateInfo layout_info{};
    layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &set_layout_;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push;
    check(vkCreatePipelineLayout(app.device, &layout_info, nullptr, &layout_), "pipeline layout");
    VkShaderModuleCreateInfo module_info{};
    module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    module_info.codeSize = sizeof(kCopyWordsSpirv);
    module_info.pCode = kCopyWordsSpirv;
    check(vkCreateShaderModule(app.device, &module_info, nullptr, &module_), "shader module");
    VkComputePipelineCreateInfo pipe{};
    pipe.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    pipe.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    pipe.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipe.stage.module = module_;
    pipe.stage.pName = "main";
    pipe.layout = layout_;
    check(vkCreateComputePipelines(app.device, VK_NULL_HANDLE, 1, &pipe, nullptr, &pipeline_),
          "compute pipeline");
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
    VkDescriptorPoolCreateInfo pool_info{};
    pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    pool_info.maxSets = 1;
    pool_info.poolSizeCount = 1;
    pool_info.pPoolSizes = &size;
    check(vkCreateDescriptorPool(app.device, &pool_info, nullptr, &pool_), "descriptor pool");
    VkDescriptorSetAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    alloc.descriptorPool = pool_;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &set_layout_;
    check(vkAllocateDescriptorSets(app.device, &alloc, &set_), "descriptor set");
    VkDescriptorBufferInfo buffers[2] = {{source, 0, VK_WHOLE_SIZE}, {frame, 0, VK_WHOLE_SIZE}};
    VkWriteDescriptorSet writes[2] = {};
    for (uint32_t i = 0; i < 2; ++i) {
      writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      writes[i].dstSet = set_;
      writes[i].dstBinding = i;
      writes[i].descriptorCount = 1;
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &buffers[i];
    }
    vkUpdateDescriptorSets(app.device, 2, writes, 0, nullptr);
    VkCommandPoolCreateInfo cmd_pool{};
    cmd_pool.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    cmd_pool.queueFamilyIndex = app.family;
    check(vkCreateCommandPool(app.device, &cmd_pool, nullptr, &cmd_pool_), "command pool");
    VkCommandBufferAllocateInfo cmd_alloc{};
    cmd_alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    cmd_alloc.commandPool = cmd_pool_;
    cmd_alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cmd_alloc.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(app.device, &cmd_alloc, &cmd_), "command buffer");
    VkCommandBufferBeginInfo begin{};
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    check(vkBeginCommandBuffer(cmd_, &begin), "begin");
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
    vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set_, 0, nullptr);
    vkCmdPushConstants(cmd_, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &words);
    vkCmdDispatch(cmd_, (words + 63) / 64, 1, 1);
    check(vkEndCommandBuffer(cmd_), "end");
    VkFenceCreateInfo fence{};
    fence.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    check(vkCreateFence(app.device, &fence, nullptr, &fence_), "fence");
  }
  ~CopyPass() {
    vkDestroyFence(app_.device, fence_, nullptr);
    vkDestroyCommandPool(app_.device, cmd_pool_, nullptr);
    vkDestroyDescriptorPool(app_.device, pool_, nullptr);
    vkDestroyPipeline(app_.device, pipeline_, nullptr);
    vkDestroyShaderModule(app_.device, module_, nullptr);
    vkDestroyPipelineLayout(app_.device, layout_, nullptr);
    vkDestroyDescriptorSetLayout(app_.device, set_layout_, nullptr);
  }

  // The copy, signalling `done`.
  void submit(VkSemaphore done) {
    VkSubmitInfo s{};
    s.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    s.commandBufferCount = 1;
    s.pCommandBuffers = &cmd_;
    s.signalSemaphoreCount = 1;
    s.pSignalSemaphores = &done;
    check(vkQueueSubmit(app_.queue_handle, 1, &s, VK_NULL_HANDLE), "vkQueueSubmit");
  }
  // An empty batch that waits for `consumed` (pvn3d's signal), fenced: the buffers are free.
  void wait_for(VkSemaphore consumed) {
    const VkPipelineStageFlags stage = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    VkSubmitInfo s{};
    s.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    s.waitSemaphoreCount = 1;
    s.pWaitSemaphores = &consumed;
    s.pWaitDstStageMask = &stage;
    check(vkQueueSubmit(app_.queue_handle, 1, &s, fence_), "vkQueueSubmit");
    check(vkWaitForFences(app_.device, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    check(vkResetFences(app_.device, 1, &fence_), "vkResetFences");
  }

 private:
  App& app_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  VkCommandPool cmd_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

TEST(ExternalDevice, EstimatesFromTheApplicationsBufferAsFromHostMemory) {
  const TinyFrame f = TinyFrame::load();
  App app;
  {
    // The frame in the application's layout: RGBA8 rows, then the u16 depth 256 bytes further.
    const int w = f.rgb.width, h = f.rgb.height;
    std::vector<uint8_t> rgba(static_cast<size_t>(w * h * 4));
    for (int i = 0; i < w * h; ++i) {
      std::memcpy(&rgba[static_cast<size_t>(4 * i)], &f.rgb.data[static_cast<size_t>(3 * i)], 3);
      rgba[static_cast<size_t>(4 * i + 3)] = 255;
    }
    const VkDeviceSize depth_offset = rgba.size() + 256;
    const VkDeviceSize bytes = depth_offset + f.depth.data.size() * 2;
    App::Buffer source = app.buffer(bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    App::Buffer frame = app.buffer(
        bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, false);
    std::memset(source.mapped, 0, bytes);
    std::memcpy(source.mapped, rgba.data(), rgba.size());
    std::memcpy(static_cast<char*>(source.mapped) + depth_offset, f.depth.data.data(),
                f.depth.data.size() * 2);
    CopyPass pass(app, source.buffer, frame.buffer, static_cast<uint32_t>(bytes / 4));
    const VkSemaphore written = app.semaphore(), consumed = app.semaphore();
    {
      const Device device = open_vulkan_device(app.vulkan_device());
      PoseEstimator est(tiny_model_path(), {}, device);
      const FrameResult want = est.estimate(f.frame());
      ASSERT_TRUE(want.usable) << want.reason;
      for (int round = 0; round < 2; ++round) {  // the buffers reused once consumed
        pass.submit(written);
        VulkanFrame vf;
        vf.color = {frame.buffer, 0, w, h, ColorFormat::kRgba8, 0};
        vf.depth = {frame.buffer, depth_offset, w, h, DepthType::kU16, 0};
        vf.camera = f.k();
        vf.depth_scale = f.scale();
        vf.wait = {{written, 0, VK_PIPELINE_STAGE_TRANSFER_BIT}};
        vf.signal = {{consumed, 0, 0}};
        const FrameResult got = est.wait(est.submit(vf));
        pass.wait_for(consumed);
        expect_same_poses(got, want);
      }
      VulkanFrame bad;
      EXPECT_EQ(error_of([&] { est.submit(bad); }), "VulkanFrame::color.buffer is VK_NULL_HANDLE");
    }
    app.destroy(written);
    app.destroy(consumed);
    app.destroy(source);
    app.destroy(frame);
  }
  for (const std::string& m : app.messages)
    ADD_FAILURE() << m;
}

TEST(ExternalDevice, TheApplicationsHandlesAreChecked) {
  App app;
  VulkanDevice d = app.vulkan_device();
  d.device = VK_NULL_HANDLE;
  EXPECT_EQ(error_of([&] { open_vulkan_device(d); }),
            "the application's Vulkan device: device is VK_NULL_HANDLE");
  d = app.vulkan_device();
  d.queue_index = 7;
  EXPECT_NE(error_of([&] {
              open_vulkan_device(d);
            }).find("the application's queue index 7 is outside queue family"),
            std::string::npos);
  d = app.vulkan_device();
  d.queue_family = 99;
  EXPECT_NE(error_of([&] {
              open_vulkan_device(d);
            }).find("the application's queue family 99 does not exist"),
            std::string::npos);
  for (const std::string& m : app.messages)
    ADD_FAILURE() << m;
}

}  // namespace
}  // namespace pvn3d::test
