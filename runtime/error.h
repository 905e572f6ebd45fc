// Errors raised by the runtime. Everything that can fail throws pvn3d::Error (or a subclass)
// with a message that says which call, input or node failed and why.
#pragma once

#include <stdexcept>
#include <string>

#include "runtime/vulkan_api.h"

namespace pvn3d {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A Vulkan call returned an error code.
class VulkanError : public Error {
 public:
  VulkanError(VkResult result, const std::string& message) : Error(message), result_(result) {}
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

// The graph is malformed: shapes that do not fit, unknown names, limits exceeded.
class GraphError : public Error {
 public:
  using Error::Error;
};

const char* vk_result_name(VkResult result);

// Throws VulkanError naming `call` when `result` is not VK_SUCCESS.
void vk_check(VkResult result, const char* call);

}  // namespace pvn3d

#define PVN3D_VK_CHECK(call) ::pvn3d::vk_check((call), #call)
