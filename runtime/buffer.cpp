#include "runtime/buffer.h"

#include <algorithm>
#include <utility>

#include "runtime/context.h"
#include "runtime/error.h"

namespace pvn3d {

using namespace vkfn;

Buffer::Buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use,
               std::string name)
    : ctx_(&ctx), size_(size), name_(std::move(name)) {
  if (size == 0) throw Error("buffer '" + name_ + "' would be empty");
  const DeviceLimits& lim = ctx.limits();
  if (size > lim.max_buffer_size || size > lim.max_memory_allocation_size) {
    throw Error(
        "buffer '" + name_ + "' needs " + std::to_string(size >> 20) +
        " MiB, more than the device allows in one buffer (" +
        std::to_string(std::min(lim.max_buffer_size, lim.max_memory_allocation_size) >> 20) +
        " MiB)");
  }
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  PVN3D_VK_CHECK(vkCreateBuffer(ctx.device(), &info, nullptr, &buffer_));

  try {
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
    uint32_t type = 0;
    switch (use) {
      case MemoryUse::kDevice:
        type = ctx.memory_type(req.memoryTypeBits, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        break;
      case MemoryUse::kUpload:
        type = ctx.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                               VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        break;
      case MemoryUse::kReadback:
        type = ctx.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                               VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
        break;
    }
    coherent_ = (ctx.memory_type_flags(type) & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;

    VkMemoryAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    VkResult r = vkAllocateMemory(ctx.device(), &alloc, nullptr, &memory_);
    if (r != VK_SUCCESS) {
      throw VulkanError(r, std::string("vkAllocateMemory failed: ") + vk_result_name(r) +
                               " allocating buffer '" + name_ + "' (" +
                               std::to_string(req.size >> 20) + " MiB)");
    }
    allocated_ = req.size;
    ctx.note_allocation(static_cast<int64_t>(allocated_));
    PVN3D_VK_CHECK(vkBindBufferMemory(ctx.device(), buffer_, memory_, 0));
    if (use != MemoryUse::kDevice)
      PVN3D_VK_CHECK(vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() {
  release();
}

Buffer::Buffer(Buffer&& o) noexcept {
  *this = std::move(o);
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
    allocated_ = std::exchange(o.allocated_, 0);
    coherent_ = o.coherent_;
    name_ = std::move(o.name_);
  }
  return *this;
}

void Buffer::release() {
  if (ctx_ == nullptr) return;
  if (mapped_) vkUnmapMemory(ctx_->device(), memory_);
  if (buffer_) vkDestroyBuffer(ctx_->device(), buffer_, nullptr);
  if (memory_) vkFreeMemory(ctx_->device(), memory_, nullptr);
  if (allocated_) ctx_->note_allocation(-static_cast<int64_t>(allocated_));
  allocated_ = 0;
  mapped_ = nullptr;
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
}

BufferViewCache::~BufferViewCache() {
  for (const auto& [key, view] : views_)
    vkDestroyBufferView(ctx_.device(), view, nullptr);
}

VkBufferView BufferViewCache::get(VkBuffer buffer, VkFormat format, VkDeviceSize offset,
                                  VkDeviceSize bytes) {
  const auto key = std::make_tuple(buffer, format, offset, bytes);
  auto it = views_.find(key);
  if (it != views_.end()) return it->second;
  VkBufferViewCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO;
  info.buffer = buffer;
  info.format = format;
  info.offset = offset;
  info.range = bytes;
  VkBufferView view = VK_NULL_HANDLE;
  PVN3D_VK_CHECK(vkCreateBufferView(ctx_.device(), &info, nullptr, &view));
  views_[key] = view;
  return view;
}

VkMappedMemoryRange Buffer::whole_range() const {
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = memory_;
  range.size = VK_WHOLE_SIZE;
  return range;
}

void Buffer::flush() const {
  if (coherent_ || mapped_ == nullptr) return;
  const VkMappedMemoryRange range = whole_range();
  PVN3D_VK_CHECK(vkFlushMappedMemoryRanges(ctx_->device(), 1, &range));
}

void Buffer::invalidate() const {
  if (coherent_ || mapped_ == nullptr) return;
  const VkMappedMemoryRange range = whole_range();
  PVN3D_VK_CHECK(vkInvalidateMappedMemoryRanges(ctx_->device(), 1, &range));
}

}  // namespace pvn3d
