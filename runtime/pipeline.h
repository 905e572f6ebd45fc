// Compute pipelines made from embedded SPIR-V plus specialisation constants, and the cache that
// shares identical ones: two nodes with the same shader and constants get the same VkPipeline.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/device_object.h"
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
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  VkPipeline handle() const { return pipeline_.get(); }
  VkPipelineLayout layout() const { return layout_.get(); }
  VkDescriptorSetLayout set_layout() const { return set_layout_.get(); }
  const ShaderInterface& interface() const { return iface_; }
  // The local size after specialisation.
  const std::array<uint32_t, 3>& local_size() const { return local_size_; }
  const std::string& name() const { return name_; }  // "gemm_texel[0=8,1=8]"

 private:
  void check_limits() const;
  void create_module(const ShaderCode& code);
  void create_layouts();
  void create_pipeline(VkPipelineCache driver_cache, const SpecConstants& spec);

  const Context& ctx_;
  std::string name_;
  ShaderInterface iface_;
  std::array<uint32_t, 3> local_size_{};
  // Declared in creation order, so destroyed in reverse.
  DeviceObject<VkShaderModule> module_;
  DeviceObject<VkDescriptorSetLayout> set_layout_;
  DeviceObject<VkPipelineLayout> layout_;
  DeviceObject<VkPipeline> pipeline_;
};

// Every pipeline of a Context, created once per (shader, specialisation), and the driver's
// VkPipelineCache behind them, loaded from and saved to `file` when one is given
// (runtime/pipeline_cache_file.h).
class PipelineCache {
 public:
  PipelineCache(const Context& ctx, std::filesystem::path file = {});
  // Saves (see save()) and destroys every pipeline.
  ~PipelineCache();
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  // The pipeline for `code` with `spec`, created on first request. Thread-safe.
  const Pipeline& get(const ShaderCode& code, const SpecConstants& spec);
  size_t size() const;
  VkPipelineCache driver_cache() const { return driver_cache_; }

  // Writes the driver's cache data to the file when pipelines were created since it was loaded
  // or last saved. A cache that cannot be written costs the next start its compiles, nothing
  // else: the reason is returned (and kept in last_error()), never thrown.
  std::string save();
  const std::filesystem::path& file() const { return file_; }
  // Bytes of driver data loaded from the file at creation (0: none, or the file was refused).
  size_t loaded_bytes() const { return loaded_bytes_; }
  // Why the file was not loaded or could not be saved; empty when all went well.
  std::string last_error() const;

 private:
  const Context& ctx_;
  std::filesystem::path file_;
  size_t loaded_bytes_ = 0;
  bool unsaved_ = false;
  std::string last_error_;
  VkPipelineCache driver_cache_ = VK_NULL_HANDLE;
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Pipeline>> pipelines_;
};

}  // namespace pvn3d
