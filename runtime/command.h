// A command pool with one primary command buffer and its fence, plus barrier helpers.
#pragma once

#include <cstdint>
#include <vector>

#include "runtime/vulkan_api.h"

namespace pvn3d {

class Context;

// Ten minutes: a full-size network on software Vulkan takes seconds, a hung GPU never ends.
constexpr uint64_t kDefaultSubmitTimeoutNs = 600ull * 1000 * 1000 * 1000;

class CommandBuffer {
 public:
  explicit CommandBuffer(const Context& ctx);
  ~CommandBuffer();
  CommandBuffer(const CommandBuffer&) = delete;
  CommandBuffer& operator=(const CommandBuffer&) = delete;

  VkCommandBuffer handle() const { return cmd_; }
  VkFence fence() const { return fence_; }
  // Starts recording; `one_time` for buffers submitted once (uploads).
  void begin(bool one_time);
  void end();
  void submit_and_wait(uint64_t timeout_ns = kDefaultSubmitTimeoutNs) const;

 private:
  const Context& ctx_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

// One global memory barrier (buffers only: we never use images).
void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);

// The compute-to-compute barrier the executor inserts between dependent dispatches.
void compute_barrier(VkCommandBuffer cmd);

class TimestampPool {
 public:
  TimestampPool(const Context& ctx, uint32_t count);
  ~TimestampPool();
  TimestampPool(const TimestampPool&) = delete;
  TimestampPool& operator=(const TimestampPool&) = delete;

  uint32_t count() const { return count_; }
  void reset(VkCommandBuffer cmd) const;
  // Writes timestamp `index` once all earlier compute work has finished.
  void write(VkCommandBuffer cmd, uint32_t index) const;
  // All timestamps of the last submission, in nanoseconds since an arbitrary origin.
  std::vector<double> read_ns() const;

 private:
  const Context& ctx_;
  VkQueryPool pool_ = VK_NULL_HANDLE;
  uint32_t count_ = 0;
};

}  // namespace pvn3d
