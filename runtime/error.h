// Errors raised by the runtime. Everything that can fail throws pvn3d::Error (or a subclass)
// with a message that says which call, input or node failed and why. The error types are the
// public ones (include/pvn3d/error.h); what is here turns VkResults into them.
#pragma once

#include "pvn3d/error.h"
#include "runtime/vulkan_api.h"

namespace pvn3d {

const char* vk_result_name(VkResult result);

// Throws VulkanError naming `call` when `result` is not VK_SUCCESS.
void vk_check(VkResult result, const char* call);

}  // namespace pvn3d

#define PVN3D_VK_CHECK(call) ::pvn3d::vk_check((call), #call)
