#include "runtime/pipeline.h"

#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/pipeline_cache_file.h"

namespace pvn3d {

using namespace vkfn;

namespace {

VkDescriptorType vk_descriptor_type(DescriptorKind kind) {
  switch (kind) {
    case DescriptorKind::kStorageBuffer:
      return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    case DescriptorKind::kUniformTexelBuffer:
      return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    case DescriptorKind::kStorageTexelBuffer:
      return VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
  }
  return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

}  // namespace

SpecConstants& SpecConstants::set(uint32_t id, uint32_t value) {
  values_[id] = value;
  return *this;
}

std::string SpecConstants::key() const {
  std::string k;
  for (const auto& [id, value] : values_) {
    if (!k.empty()) k += ",";
    k += std::to_string(id) + "=" + std::to_string(value);
  }
  return k;
}

Pipeline::Pipeline(const Context& ctx, VkPipelineCache driver_cache, const ShaderCode& code,
                   const SpecConstants& spec)
    : ctx_(ctx), name_(std::string(code.name) + "[" + spec.key() + "]") {
  iface_ = reflect_compute_shader(code.words, std::string(code.name));
  local_size_ = iface_.local_size;
  for (int d = 0; d < 3; ++d) {
    const int id = iface_.local_size_spec_id[d];
    if (id < 0) continue;
    auto it = spec.values().find(static_cast<uint32_t>(id));
    if (it != spec.values().end()) local_size_[d] = it->second;
  }
  check_limits();
  create_module(code);
  create_layouts();
  create_pipeline(driver_cache, spec);
}

// Drivers may fail pipeline creation silently (or crash) on an oversized local size or push
// block; refuse those here with the limit named.
void Pipeline::check_limits() const {
  const DeviceLimits& lim = ctx_.limits();
  uint64_t invocations = 1;
  for (int d = 0; d < 3; ++d) {
    if (local_size_[d] == 0 || local_size_[d] > lim.max_compute_workgroup_size[d]) {
      throw Error("pipeline " + name_ + ": local size " + std::to_string(local_size_[d]) +
                  " in dimension " + std::to_string(d) + " is outside the device's 1.." +
                  std::to_string(lim.max_compute_workgroup_size[d]));
    }
    invocations *= local_size_[d];
  }
  if (invocations > lim.max_compute_workgroup_invocations) {
    throw Error("pipeline " + name_ + ": " + std::to_string(invocations) +
                " invocations per workgroup, more than the device's " +
                std::to_string(lim.max_compute_workgroup_invocations));
  }
  if (iface_.push_constant_bytes > lim.max_push_constants_size) {
    throw Error("pipeline " + name_ + ": " + std::to_string(iface_.push_constant_bytes) +
                " bytes of push constants, more than the device's " +
                std::to_string(lim.max_push_constants_size));
  }
  if (ctx_.uses_push_descriptors() && iface_.bindings.size() > lim.max_push_descriptors) {
    throw Error("pipeline " + name_ + ": " + std::to_string(iface_.bindings.size()) +
                " bindings, more than the device pushes (" +
                std::to_string(lim.max_push_descriptors) + ")");
  }
}

void Pipeline::create_module(const ShaderCode& code) {
  VkShaderModuleCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  info.codeSize = code.words.size() * sizeof(uint32_t);
  info.pCode = code.words.data();
  VkShaderModule module = VK_NULL_HANDLE;
  PVN3D_VK_CHECK(vkCreateShaderModule(ctx_.device(), &info, nullptr, &module));
  module_ = {ctx_.device(), module, vkDestroyShaderModule};
}

// One descriptor set (set 0) with the reflected bindings, pushed where the device can.
void Pipeline::create_layouts() {
  VkDevice dev = ctx_.device();
  std::vector<VkDescriptorSetLayoutBinding> bindings;
  for (uint32_t b = 0; b < iface_.bindings.size(); ++b) {
    VkDescriptorSetLayoutBinding lb{};
    lb.binding = b;
    lb.descriptorType = vk_descriptor_type(iface_.bindings[b].kind);
    lb.descriptorCount = 1;
    lb.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    bindings.push_back(lb);
  }
  VkDescriptorSetLayoutCreateInfo set_info{};
  set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  set_info.flags =
      ctx_.uses_push_descriptors() ? VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR : 0;
  set_info.bindingCount = static_cast<uint32_t>(bindings.size());
  set_info.pBindings = bindings.data();
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  PVN3D_VK_CHECK(vkCreateDescriptorSetLayout(dev, &set_info, nullptr, &set_layout));
  set_layout_ = {dev, set_layout, vkDestroyDescriptorSetLayout};

  VkPushConstantRange push{};
  push.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  push.size = iface_.push_constant_bytes;
  VkPipelineLayoutCreateInfo layout_info{};
  layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = set_layout_.address();
  layout_info.pushConstantRangeCount = push.size > 0 ? 1 : 0;
  layout_info.pPushConstantRanges = &push;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  PVN3D_VK_CHECK(vkCreatePipelineLayout(dev, &layout_info, nullptr, &layout));
  layout_ = {dev, layout, vkDestroyPipelineLayout};
}

void Pipeline::create_pipeline(VkPipelineCache driver_cache, const SpecConstants& spec) {
  // Every specialisation constant is 32 bits, packed in id order.
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<uint32_t> data;
  for (const auto& [id, value] : spec.values()) {
    VkSpecializationMapEntry e{};
    e.constantID = id;
    e.offset = static_cast<uint32_t>(data.size() * sizeof(uint32_t));
    e.size = sizeof(uint32_t);
    entries.push_back(e);
    data.push_back(value);
  }
  VkSpecializationInfo spec_info{};
  spec_info.mapEntryCount = static_cast<uint32_t>(entries.size());
  spec_info.pMapEntries = entries.data();
  spec_info.dataSize = data.size() * sizeof(uint32_t);
  spec_info.pData = data.data();

  VkComputePipelineCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module_.get();
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec_info;
  info.layout = layout_.get();
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkResult r = vkCreateComputePipelines(ctx_.device(), driver_cache, 1, &info, nullptr, &pipeline);
  if (r != VK_SUCCESS)
    throw VulkanError(r, "vkCreateComputePipelines failed for " + name_ + ": " + vk_result_name(r));
  pipeline_ = {ctx_.device(), pipeline, vkDestroyPipeline};
}

PipelineCache::PipelineCache(const Context& ctx, std::filesystem::path file)
    : ctx_(ctx), file_(std::move(file)) {
  PipelineCacheData initial;
  if (!file_.empty()) initial = read_pipeline_cache(file_, ctx.info());
  last_error_ = initial.refused;
  VkPipelineCacheCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO;
  info.initialDataSize = initial.data.size();
  info.pInitialData = initial.data.empty() ? nullptr : initial.data.data();
  VkResult r = vkCreatePipelineCache(ctx.device(), &info, nullptr, &driver_cache_);
  if (r != VK_SUCCESS && !initial.data.empty()) {
    // The checks of pipeline_cache_file.h passed, yet the driver refused the data: start empty.
    last_error_ = file_.string() + ": the driver refused its data (" + vk_result_name(r) + ")";
    info.initialDataSize = 0;
    info.pInitialData = nullptr;
    initial.data.clear();
    r = vkCreatePipelineCache(ctx.device(), &info, nullptr, &driver_cache_);
  }
  vk_check(r, "vkCreatePipelineCache");
  loaded_bytes_ = initial.data.size();
}

PipelineCache::~PipelineCache() {
  save();
  pipelines_.clear();
  vkDestroyPipelineCache(ctx_.device(), driver_cache_, nullptr);
}

std::string PipelineCache::save() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (file_.empty() || !unsaved_) return "";
  size_t size = 0;
  VkResult r = vkGetPipelineCacheData(ctx_.device(), driver_cache_, &size, nullptr);
  std::vector<uint8_t> data(size);
  if (r == VK_SUCCESS && size > 0) {
    r = vkGetPipelineCacheData(ctx_.device(), driver_cache_, &size, data.data());
  }
  data.resize(size);
  std::string why;
  if (r != VK_SUCCESS) {
    why = "vkGetPipelineCacheData failed: " + std::string(vk_result_name(r));
  } else {
    why = write_pipeline_cache(file_, data);
  }
  unsaved_ = !why.empty();
  if (!why.empty()) last_error_ = why;
  return why;
}

std::string PipelineCache::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

const Pipeline& PipelineCache::get(const ShaderCode& code, const SpecConstants& spec) {
  std::string key = std::string(code.name) + "[" + spec.key() + "]";
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return *it->second;
  auto pipeline = std::make_unique<Pipeline>(ctx_, driver_cache_, code, spec);
  unsaved_ = true;
  const Pipeline& ref = *pipeline;
  pipelines_.emplace(std::move(key), std::move(pipeline));
  return ref;
}

size_t PipelineCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pipelines_.size();
}

}  // namespace pvn3d
