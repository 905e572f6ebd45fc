#include "runtime/command.h"

#include "runtime/context.h"
#include "runtime/error.h"

namespace pvn3d {

using namespace vkfn;

CommandBuffer::CommandBuffer(const Context& ctx) : ctx_(ctx) {
  VkDevice dev = ctx.device();
  VkCommandPoolCreateInfo pool{};
  pool.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = ctx.queue_family();
  PVN3D_VK_CHECK(vkCreateCommandPool(dev, &pool, nullptr, &pool_));
  try {
    VkCommandBufferAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    alloc.commandPool = pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    PVN3D_VK_CHECK(vkAllocateCommandBuffers(dev, &alloc, &cmd_));
    VkFenceCreateInfo fence{};
    fence.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    PVN3D_VK_CHECK(vkCreateFence(dev, &fence, nullptr, &fence_));
  } catch (...) {
    vkDestroyCommandPool(dev, pool_, nullptr);
    throw;
  }
}

CommandBuffer::~CommandBuffer() {
  vkDestroyFence(ctx_.device(), fence_, nullptr);
  // Destroying the pool frees cmd_ too, but the validation layer (1.3.239) leaks its
  // synchronization state for command buffers freed that way; free it explicitly.
  vkFreeCommandBuffers(ctx_.device(), pool_, 1, &cmd_);
  vkDestroyCommandPool(ctx_.device(), pool_, nullptr);
}

void CommandBuffer::begin(bool one_time) {
  VkCommandBufferBeginInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  info.flags = one_time ? VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT : 0;
  PVN3D_VK_CHECK(vkBeginCommandBuffer(cmd_, &info));
}

void CommandBuffer::end() {
  PVN3D_VK_CHECK(vkEndCommandBuffer(cmd_));
}

void CommandBuffer::submit_and_wait(uint64_t timeout_ns) const {
  ctx_.submit_and_wait(cmd_, fence_, timeout_ns);
}

void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = src_access;
  barrier.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

void compute_barrier(VkCommandBuffer cmd) {
  memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                 VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

TimestampPool::TimestampPool(const Context& ctx, uint32_t count) : ctx_(ctx), count_(count) {
  if (ctx.info().timestamp_valid_bits == 0)
    throw Error("device '" + ctx.info().name + "' has no timestamps on its compute queue");
  VkQueryPoolCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = count;
  PVN3D_VK_CHECK(vkCreateQueryPool(ctx.device(), &info, nullptr, &pool_));
}

TimestampPool::~TimestampPool() {
  vkDestroyQueryPool(ctx_.device(), pool_, nullptr);
}

void TimestampPool::reset(VkCommandBuffer cmd) const {
  vkCmdResetQueryPool(cmd, pool_, 0, count_);
}

void TimestampPool::write(VkCommandBuffer cmd, uint32_t index) const {
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, pool_, index);
}

std::vector<double> TimestampPool::read_ns() const {
  std::vector<uint64_t> ticks(count_);
  PVN3D_VK_CHECK(vkGetQueryPoolResults(ctx_.device(), pool_, 0, count_, ticks.size() * 8,
                                       ticks.data(), 8,
                                       VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const uint32_t bits = ctx_.info().timestamp_valid_bits;
  const uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  std::vector<double> ns(count_);
  for (uint32_t i = 0; i < count_; ++i)
    ns[i] = static_cast<double>(ticks[i] & mask) * ctx_.limits().timestamp_period_ns;
  return ns;
}

}  // namespace pvn3d
