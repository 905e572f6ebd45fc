// Buffer: one VkBuffer bound to its own allocation. Move-only.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <tuple>

#include "runtime/vulkan_api.h"

namespace pvn3d {

class Context;

enum class MemoryUse {
  kDevice,    // device-local; the host never touches it
  kUpload,    // host-visible, written by the host, read by the device
  kReadback,  // host-visible (cached when possible), written by the device, read by the host
};

class Buffer {
 public:
  Buffer() = default;
  // `name` appears in error messages ("out of device memory allocating 'arena 0' (312 MiB)").
  Buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use,
         std::string name);
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  const std::string& name() const { return name_; }
  // Host pointer for kUpload/kReadback buffers; nullptr for kDevice.
  void* mapped() const { return mapped_; }

  // Make host writes visible to the device / device writes visible to the host. No-ops on
  // coherent memory.
  void flush() const;
  void invalidate() const;

 private:
  void release();
  VkMappedMemoryRange whole_range() const;

  const Context* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  VkDeviceSize allocated_ = 0;  // counted in the context's device memory in use
  bool coherent_ = true;
  std::string name_;
};

// Texel-buffer views, created on first request for a (buffer, format, range) and destroyed with
// the cache, also when its owner's constructor throws half-way.
class BufferViewCache {
 public:
  explicit BufferViewCache(const Context& ctx) : ctx_(ctx) {}
  ~BufferViewCache();
  BufferViewCache(const BufferViewCache&) = delete;
  BufferViewCache& operator=(const BufferViewCache&) = delete;

  VkBufferView get(VkBuffer buffer, VkFormat format, VkDeviceSize offset, VkDeviceSize bytes);
  size_t size() const { return views_.size(); }

 private:
  const Context& ctx_;
  std::map<std::tuple<VkBuffer, VkFormat, VkDeviceSize, VkDeviceSize>, VkBufferView> views_;
};

// The usage every tensor arena gets: bound as storage or texel buffer, copied to and from.
constexpr VkBufferUsageFlags kTensorBufferUsage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
    VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
    VK_BUFFER_USAGE_TRANSFER_DST_BIT;

}  // namespace pvn3d
