#include "runtime/error.h"

#include <string>

namespace pvn3d {

// Out of line, so that each class has one typeinfo, exported from a shared libpvn3d: an app
// catches what the library throws.
Error::Error(const std::string& message) : std::runtime_error(message) {}
Error::~Error() = default;
VulkanError::VulkanError(int32_t result, const std::string& message)
    : Error(message), result_(result) {}
VulkanError::~VulkanError() = default;
GraphError::GraphError(const std::string& message) : Error(message) {}
GraphError::~GraphError() = default;

const char* vk_result_name(VkResult result) {
  switch (result) {
#define PVN3D_RESULT(r) \
  case r:               \
    return #r;
    PVN3D_RESULT(VK_SUCCESS)
    PVN3D_RESULT(VK_NOT_READY)
    PVN3D_RESULT(VK_TIMEOUT)
    PVN3D_RESULT(VK_EVENT_SET)
    PVN3D_RESULT(VK_EVENT_RESET)
    PVN3D_RESULT(VK_INCOMPLETE)
    PVN3D_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    PVN3D_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    PVN3D_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    PVN3D_RESULT(VK_ERROR_DEVICE_LOST)
    PVN3D_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    PVN3D_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    PVN3D_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    PVN3D_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    PVN3D_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    PVN3D_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    PVN3D_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    PVN3D_RESULT(VK_ERROR_FRAGMENTED_POOL)
    PVN3D_RESULT(VK_ERROR_UNKNOWN)
    PVN3D_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    PVN3D_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    PVN3D_RESULT(VK_ERROR_FRAGMENTATION)
    PVN3D_RESULT(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    PVN3D_RESULT(VK_PIPELINE_COMPILE_REQUIRED)
#undef PVN3D_RESULT
    default:
      return "VK_RESULT_UNKNOWN";
  }
}

void vk_check(VkResult result, const char* call) {
  if (result == VK_SUCCESS) return;
  std::string message = std::string(call) + " failed: " + vk_result_name(result) + " (" +
                        std::to_string(static_cast<int>(result)) + ")";
  if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY) message += ": the device is out of memory";
  if (result == VK_ERROR_DEVICE_LOST) message += ": the device was lost (driver reset or crash)";
  throw VulkanError(result, message);
}

}  // namespace pvn3d
