// Files that other processes may read while this one writes them (the caches in the per-user
// cache folder): written to a temporary name in the same folder and renamed over the old file,
// so a reader sees the old file or the new one, never half of one.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace pvn3d {

// Writes `bytes` to `path`, creating its folder. Returns the reason on failure, empty on success.
std::string write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace pvn3d
