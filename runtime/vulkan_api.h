// The Vulkan entry points pvn3d uses, loaded at run time from libvulkan.so.1.
//
// Why not link libvulkan directly: a binary linked against it cannot even start on a machine
// without the loader, so the user would get a dynamic-linker error instead of a message naming
// the packages to install. With dlopen we can say exactly what is missing.
#pragma once

#define VK_NO_PROTOTYPES
#include <vulkan/vulkan.h>

namespace pvn3d::vkfn {

#define PVN3D_VK_GLOBAL_FUNCTIONS(X)        \
  X(vkCreateInstance)                       \
  X(vkEnumerateInstanceExtensionProperties) \
  X(vkEnumerateInstanceLayerProperties)     \
  X(vkEnumerateInstanceVersion)

// Core instance- and device-level commands. Fetched through vkGetInstanceProcAddr, which returns
// loader trampolines that are valid for every instance and device.
#define PVN3D_VK_INSTANCE_FUNCTIONS(X)        \
  X(vkDestroyInstance)                        \
  X(vkEnumeratePhysicalDevices)               \
  X(vkGetPhysicalDeviceProperties)            \
  X(vkGetPhysicalDeviceProperties2)           \
  X(vkGetPhysicalDeviceFeatures2)             \
  X(vkGetPhysicalDeviceQueueFamilyProperties) \
  X(vkGetPhysicalDeviceMemoryProperties)      \
  X(vkGetPhysicalDeviceFormatProperties)      \
  X(vkEnumerateDeviceExtensionProperties)     \
  X(vkCreateDevice)                           \
  X(vkGetDeviceProcAddr)                      \
  X(vkDestroyDevice)                          \
  X(vkGetDeviceQueue)                         \
  X(vkDeviceWaitIdle)                         \
  X(vkQueueSubmit)                            \
  X(vkCreateBuffer)                           \
  X(vkDestroyBuffer)                          \
  X(vkGetBufferMemoryRequirements)            \
  X(vkAllocateMemory)                         \
  X(vkFreeMemory)                             \
  X(vkBindBufferMemory)                       \
  X(vkMapMemory)                              \
  X(vkUnmapMemory)                            \
  X(vkFlushMappedMemoryRanges)                \
  X(vkInvalidateMappedMemoryRanges)           \
  X(vkCreateBufferView)                       \
  X(vkDestroyBufferView)                      \
  X(vkCreateShaderModule)                     \
  X(vkDestroyShaderModule)                    \
  X(vkCreateDescriptorSetLayout)              \
  X(vkDestroyDescriptorSetLayout)             \
  X(vkCreatePipelineLayout)                   \
  X(vkDestroyPipelineLayout)                  \
  X(vkCreateComputePipelines)                 \
  X(vkDestroyPipeline)                        \
  X(vkCreatePipelineCache)                    \
  X(vkGetPipelineCacheData)                   \
  X(vkDestroyPipelineCache)                   \
  X(vkCreateDescriptorPool)                   \
  X(vkDestroyDescriptorPool)                  \
  X(vkAllocateDescriptorSets)                 \
  X(vkUpdateDescriptorSets)                   \
  X(vkCreateCommandPool)                      \
  X(vkDestroyCommandPool)                     \
  X(vkAllocateCommandBuffers)                 \
  X(vkFreeCommandBuffers)                     \
  X(vkBeginCommandBuffer)                     \
  X(vkEndCommandBuffer)                       \
  X(vkCmdBindPipeline)                        \
  X(vkCmdBindDescriptorSets)                  \
  X(vkCmdPushConstants)                       \
  X(vkCmdDispatch)                            \
  X(vkCmdPipelineBarrier)                     \
  X(vkCmdCopyBuffer)                          \
  X(vkCmdFillBuffer)                          \
  X(vkCmdResetQueryPool)                      \
  X(vkCmdWriteTimestamp)                      \
  X(vkCreateQueryPool)                        \
  X(vkDestroyQueryPool)                       \
  X(vkGetQueryPoolResults)                    \
  X(vkCreateFence)                            \
  X(vkDestroyFence)                           \
  X(vkWaitForFences)                          \
  X(vkGetFenceStatus)                         \
  X(vkResetFences)

// Extension commands a device may lack: nullptr when the loader does not provide them (callers
// check, and use them only for devices that list the extension).
#define PVN3D_VK_OPTIONAL_INSTANCE_FUNCTIONS(X) X(vkGetPhysicalDeviceCooperativeMatrixPropertiesNV)

#define PVN3D_VK_DECLARE(name) extern PFN_##name name;
PVN3D_VK_DECLARE(vkGetInstanceProcAddr)
PVN3D_VK_GLOBAL_FUNCTIONS(PVN3D_VK_DECLARE)
PVN3D_VK_INSTANCE_FUNCTIONS(PVN3D_VK_DECLARE)
PVN3D_VK_OPTIONAL_INSTANCE_FUNCTIONS(PVN3D_VK_DECLARE)
#undef PVN3D_VK_DECLARE

// Opens the loader and fetches the global commands. Thread-safe, runs once; throws
// pvn3d::Error naming the packages to install when the loader is missing.
void load_loader();

// Fetches the instance- and device-level commands through `instance`. Called by Context after
// it created its instance; later calls are no-ops.
void load_instance_functions(VkInstance instance);

}  // namespace pvn3d::vkfn
