// Descriptor sets for devices without VK_KHR_push_descriptor. A plan allocates every set once, at
// record time, from pools it owns; pools are sized by our own count of what each holds (drivers
// differ in how strictly they enforce pool sizes, so we never rely on an allocation failing).
#pragma once

#include <cstdint>
#include <vector>

#include "runtime/vulkan_api.h"

namespace pvn3d {

class Context;

class DescriptorArena {
 public:
  explicit DescriptorArena(const Context& ctx);
  ~DescriptorArena();
  DescriptorArena(const DescriptorArena&) = delete;
  DescriptorArena& operator=(const DescriptorArena&) = delete;

  // A set for `layout` holding `storage` storage buffers, `uniform_texel` uniform texel buffers
  // and `storage_texel` storage texel buffers.
  VkDescriptorSet allocate(VkDescriptorSetLayout layout, uint32_t storage, uint32_t uniform_texel,
                           uint32_t storage_texel);

 private:
  struct Pool {
    VkDescriptorPool pool = VK_NULL_HANDLE;
    uint32_t sets = 0, storage = 0, uniform_texel = 0, storage_texel = 0;  // remaining
  };
  void add_pool(uint32_t storage, uint32_t uniform_texel, uint32_t storage_texel);

  const Context& ctx_;
  std::vector<Pool> pools_;
};

}  // namespace pvn3d
