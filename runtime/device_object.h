// A Vulkan object owned by one VkDevice, destroyed with it: the smallest RAII handle, so that a
// constructor that creates several objects needs no catch-all cleanup (members already made are
// destroyed when a later step throws).
#pragma once

#include <utility>

#include "runtime/vulkan_api.h"

namespace pvn3d {

template <typename Handle>
class DeviceObject {
 public:
  using Destroy = void(VKAPI_PTR*)(VkDevice, Handle, const VkAllocationCallbacks*);

  DeviceObject() = default;
  DeviceObject(VkDevice device, Handle handle, Destroy destroy)
      : device_(device), handle_(handle), destroy_(destroy) {}
  ~DeviceObject() { reset(); }
  DeviceObject(DeviceObject&& o) noexcept
      : device_(o.device_), handle_(std::exchange(o.handle_, Handle{})), destroy_(o.destroy_) {}
  DeviceObject& operator=(DeviceObject&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      handle_ = std::exchange(o.handle_, Handle{});
      destroy_ = o.destroy_;
    }
    return *this;
  }
  DeviceObject(const DeviceObject&) = delete;
  DeviceObject& operator=(const DeviceObject&) = delete;

  Handle get() const { return handle_; }
  const Handle* address() const { return &handle_; }

  void reset() {
    if (handle_ != Handle{} && destroy_ != nullptr) destroy_(device_, handle_, nullptr);
    handle_ = Handle{};
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Handle handle_{};
  Destroy destroy_ = nullptr;
};

}  // namespace pvn3d
