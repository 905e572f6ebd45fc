// Compute pipelines made from embedded SPIR-V plus specialisation constants, and the cache that
// shares identical ones: two nodes with the same shader and constants get the same VkPipeline.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/spirv_reflect.h"
#include "runtime/vulkan_api.h"

namespace pvn3d {

class Context;

struct ShaderCode {
  std::string_view name;
  std::span<const uint32_t> words;
};

// Specialisation constants by id; every value is 32 bits (bool, int, uint or float).
class SpecConstants {
 public:
  SpecConstants& set(uint32_t id, uint32_t value);
  SpecConstants& set_int(uint32_t id, int32_t value) {
    return set(id, static_cast<uint32_t>(value));
  }
  SpecConstants& set_bool(uint32_t id, bool value) { return set(id, value ? 1u : 0u); }
  SpecConstants& set_float(uint32_t id, float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    return set(id, bits);
  }
  const std::map<uint32_t, uint32_t>& values() const { return values_; }
  std::string key() const;  // "0=8,1=8,2=1"

 private:
  std::map<uint32_t, uint32_t> values_;
};

class Pipeline {
 public:
  // `driver_cache` may be VK_NULL_HANDLE.
  Pipeline(const Context& ctx, VkPipelineCache driver_cache, const ShaderCode& code,
           const SpecConstants& spec);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }
  const ShaderInterface& interface() const { return iface_; }
  // The local size after specialisation.
  const std::array<uint32_t, 3>& local_size() const { return local_size_; }
  const std::string& name() const { return name_; }  // "gemm_texel[0=8,1=8]"

 private:
  const Context& ctx_;
  std::string name_;
  ShaderInterface iface_;
  std::array<uint32_t, 3> local_size_{};
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

class PipelineCache {
 public:
  explicit PipelineCache(const Context& ctx);
  ~PipelineCache();
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  // The pipeline for `code` with `spec`, created on first request. Thread-safe.
  const Pipeline& get(const ShaderCode& code, const SpecConstants& spec);
  size_t size() const;
  VkPipelineCache driver_cache() const { return driver_cache_; }

 private:
  const Context& ctx_;
  VkPipelineCache driver_cache_ = VK_NULL_HANDLE;
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Pipeline>> pipelines_;
};

}  // namespace pvn3d
