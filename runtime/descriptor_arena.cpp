#include "runtime/descriptor_arena.h"

#include <algorithm>

#include "runtime/context.h"
#include "runtime/error.h"

namespace pvn3d {

using namespace vkfn;

namespace {
constexpr uint32_t kSetsPerPool = 128;
constexpr uint32_t kStoragePerPool = kSetsPerPool * 6;
constexpr uint32_t kTexelPerPool = kSetsPerPool * 2;
}  // namespace

DescriptorArena::DescriptorArena(const Context& ctx) : ctx_(ctx) {}

DescriptorArena::~DescriptorArena() {
  for (const Pool& p : pools_)
    vkDestroyDescriptorPool(ctx_.device(), p.pool, nullptr);
}

void DescriptorArena::add_pool(uint32_t storage, uint32_t uniform_texel, uint32_t storage_texel) {
  Pool p;
  p.sets = kSetsPerPool;
  p.storage = std::max(kStoragePerPool, storage);
  p.uniform_texel = std::max(kTexelPerPool, uniform_texel);
  p.storage_texel = std::max(kTexelPerPool, storage_texel);
  VkDescriptorPoolSize sizes[3] = {
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, p.storage},
      {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, p.uniform_texel},
      {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, p.storage_texel},
  };
  VkDescriptorPoolCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  info.maxSets = p.sets;
  info.poolSizeCount = 3;
  info.pPoolSizes = sizes;
  PVN3D_VK_CHECK(vkCreateDescriptorPool(ctx_.device(), &info, nullptr, &p.pool));
  pools_.push_back(p);
}

VkDescriptorSet DescriptorArena::allocate(VkDescriptorSetLayout layout, uint32_t storage,
                                          uint32_t uniform_texel, uint32_t storage_texel) {
  if (pools_.empty() || pools_.back().sets == 0 || pools_.back().storage < storage ||
      pools_.back().uniform_texel < uniform_texel || pools_.back().storage_texel < storage_texel)
    add_pool(storage, uniform_texel, storage_texel);
  Pool& p = pools_.back();
  VkDescriptorSetAllocateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  info.descriptorPool = p.pool;
  info.descriptorSetCount = 1;
  info.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  PVN3D_VK_CHECK(vkAllocateDescriptorSets(ctx_.device(), &info, &set));
  p.sets -= 1;
  p.storage -= storage;
  p.uniform_texel -= uniform_texel;
  p.storage_texel -= storage_texel;
  return set;
}

}  // namespace pvn3d
