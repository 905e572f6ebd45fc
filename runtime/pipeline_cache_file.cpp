#include "runtime/pipeline_cache_file.h"

#include "runtime/atomic_file.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <system_error>

namespace pvn3d {

namespace {

constexpr char kMagic[8] = {'P', 'V', 'N', '3', 'D', 'P', 'C', '1'};
// magic, data size (u64), FNV-1a 64 of the data (u64), all little-endian as the machine writes.
constexpr size_t kFileHeaderBytes = sizeof(kMagic) + 2 * sizeof(uint64_t);
// VkPipelineCacheHeaderVersionOne: headerSize, headerVersion, vendorID, deviceID (u32 each), then
// pipelineCacheUUID.
constexpr size_t kVulkanHeaderBytes = 4 * sizeof(uint32_t) + VK_UUID_SIZE;

uint64_t fnv1a64(std::span<const uint8_t> bytes) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

uint32_t u32_at(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

std::string hex(uint64_t v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*llx", digits, static_cast<unsigned long long>(v));
  return buf;
}

// Why Vulkan's own header in `data` does not belong to `info`, or "".
std::string vulkan_header_mismatch(std::span<const uint8_t> data, const DeviceInfo& info) {
  if (data.size() < kVulkanHeaderBytes) return "shorter than Vulkan's pipeline cache header";
  const uint32_t header_size = u32_at(data.data());
  if (header_size < kVulkanHeaderBytes || header_size > data.size()) {
    return "Vulkan header size " + std::to_string(header_size) + " is invalid";
  }
  if (u32_at(data.data() + 4) != VK_PIPELINE_CACHE_HEADER_VERSION_ONE) {
    return "Vulkan header version " + std::to_string(u32_at(data.data() + 4)) + " is not 1";
  }
  if (u32_at(data.data() + 8) != info.vendor_id || u32_at(data.data() + 12) != info.device_id) {
    return "written for another device (vendor " + hex(u32_at(data.data() + 8), 4) + ", device " +
           hex(u32_at(data.data() + 12), 4) + ")";
  }
  if (std::memcmp(data.data() + 16, info.pipeline_cache_uuid.data(), VK_UUID_SIZE) != 0) {
    return "written by another driver build (pipelineCacheUUID differs)";
  }
  return "";
}

}  // namespace

std::string device_cache_key(const DeviceInfo& info) {
  std::string uuid;
  for (uint8_t b : info.pipeline_cache_uuid)
    uuid += hex(b, 2);
  return hex(info.vendor_id, 4) + "-" + hex(info.device_id, 4) + "-" + hex(info.driver_version, 8) +
         "-" + uuid;
}

std::string pipeline_cache_file_name(const DeviceInfo& info) {
  return "pipelines-" + device_cache_key(info) + ".bin";
}

std::filesystem::path pipeline_cache_dir(const std::string& own, const std::string& xdg_cache_home,
                                         const std::string& home) {
  if (own == "off") return {};
  if (!own.empty()) return own;
  if (!xdg_cache_home.empty()) return std::filesystem::path(xdg_cache_home) / "pvn3d-vk";
  if (!home.empty()) return std::filesystem::path(home) / ".cache" / "pvn3d-vk";
  return {};
}

PipelineCacheData read_pipeline_cache(const std::filesystem::path& path, const DeviceInfo& info) {
  PipelineCacheData out;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return out;
  if (!std::filesystem::is_regular_file(path, ec)) {
    out.refused = path.string() + ": not a regular file";
    return out;
  }
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec || size < kFileHeaderBytes || size > kMaxPipelineCacheBytes) {
    out.refused = path.string() + ": size " + std::to_string(size) + " is outside " +
                  std::to_string(kFileHeaderBytes) + " .. " +
                  std::to_string(kMaxPipelineCacheBytes) + " bytes";
    return out;
  }
  std::vector<uint8_t> bytes(size);
  std::ifstream in(path, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
    out.refused = path.string() + ": could not be read";
    return out;
  }
  uint64_t data_size, checksum;
  std::memcpy(&data_size, bytes.data() + sizeof(kMagic), sizeof data_size);
  std::memcpy(&checksum, bytes.data() + sizeof(kMagic) + sizeof data_size, sizeof checksum);
  const std::span<const uint8_t> data(bytes.data() + kFileHeaderBytes, size - kFileHeaderBytes);
  std::string why;
  if (std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    why = "not a pvn3d-vk pipeline cache file";
  } else if (data_size != data.size()) {
    why = "truncated: header says " + std::to_string(data_size) + " bytes of data, file has " +
          std::to_string(data.size());
  } else if (fnv1a64(data) != checksum) {
    why = "checksum mismatch (corrupt)";
  } else {
    why = vulkan_header_mismatch(data, info);
  }
  if (!why.empty()) {
    out.refused = path.string() + ": " + why;
    return out;
  }
  out.data.assign(data.begin(), data.end());
  return out;
}

std::string write_pipeline_cache(const std::filesystem::path& path, std::span<const uint8_t> data) {
  const uint64_t size = data.size(), checksum = fnv1a64(data);
  std::string bytes(kMagic, sizeof(kMagic));
  bytes.append(reinterpret_cast<const char*>(&size), sizeof size);
  bytes.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  bytes.append(reinterpret_cast<const char*>(data.data()), data.size());
  return write_file_atomically(path, bytes);
}

}  // namespace pvn3d
