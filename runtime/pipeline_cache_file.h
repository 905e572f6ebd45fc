// The driver's pipeline cache kept on disk between processes. Creating a pipeline compiles its
// shader for the device; a driver given the data of an earlier VkPipelineCache can skip that, so
// an app's second start creates its pipelines without compiling (on GPUs; lavapipe keeps its own
// shader cache, see docs/developing.md "Pipeline cache").
//
// One file per device and driver build: pipelines-<vendor>-<device>-<driver>-<uuid>.bin in the
// cache folder. The file is untrusted input to the driver, which may not survive corrupt data, so
// it carries its own header (magic, size, 64-bit FNV-1a checksum) and the data's Vulkan header
// (VkPipelineCacheHeaderVersionOne) must name this device and its pipelineCacheUUID; anything
// else is ignored with the reason, never handed to the driver. Writes are atomic (a temporary
// file renamed over the old one), so processes sharing the folder never read half a file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "runtime/device_info.h"

namespace pvn3d {

// What names one device and driver build in the cache folder's file names: vendor, device and
// driver version, and the pipelineCacheUUID: "10de-2330-9b1c4000-<32 hex digits>".
std::string device_cache_key(const DeviceInfo& info);
// "pipelines-<device_cache_key>.bin"
std::string pipeline_cache_file_name(const DeviceInfo& info);

// The folder the environment's values ask for (ContextOptions::from_environment passes them):
// `own` ($PVN3D_PIPELINE_CACHE_DIR); else `xdg_cache_home`/pvn3d-vk; else `home`/.cache/pvn3d-vk;
// empty when all are empty or `own` is "off".
std::filesystem::path pipeline_cache_dir(const std::string& own, const std::string& xdg_cache_home,
                                         const std::string& home);

struct PipelineCacheData {
  std::vector<uint8_t> data;  // what vkCreatePipelineCache may be given; empty when refused
  std::string refused;        // why the file was not used; empty when used or absent
};

// The cache data in `path` for the device `info`. A missing file gives empty data and no reason.
PipelineCacheData read_pipeline_cache(const std::filesystem::path& path, const DeviceInfo& info);

// Writes `data` (from vkGetPipelineCacheData) to `path` atomically, creating its folder. Returns
// the reason on failure, empty on success.
std::string write_pipeline_cache(const std::filesystem::path& path, std::span<const uint8_t> data);

// The largest file read (bytes): a cache of every pipeline pvn3d has is well under 64 MiB.
constexpr uint64_t kMaxPipelineCacheBytes = 256ull << 20;

}  // namespace pvn3d
