// Shader variants chosen per device by measurement, not by name. An op with several correct
// variants for one shape (the GEMM's register blocks, kernels/gemm.h) asks the tuner; the tuner
// times each candidate once on this device, keeps the fastest, and remembers the choice in memory
// and on disk, keyed by device, driver build and shape, so that later plans and later processes
// pay nothing. The best variant differs between GPUs and even between CPUs under lavapipe (AVX2
// against AVX-512 register files: bench/RESULTS.md).
//
// The file, variants-<device_cache_key>.json in the cache folder (runtime/pipeline_cache_file.h),
// is untrusted: anything that does not parse, names another device or a variant that is not a
// candidate any more is ignored with the reason (last_error()) and measured again; writes are
// atomic (runtime/atomic_file.h).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "runtime/device_info.h"

namespace pvn3d {

struct TunedChoice {
  std::string op, shape, variant;
  std::map<std::string, double> ms;  // candidate -> measured time; empty when read from the file
};

class VariantTuner {
 public:
  // `path` empty: choices live in memory only.
  VariantTuner(const DeviceInfo& device, std::filesystem::path path);

  // The variant of op family `op` for `shape` (a string naming every dimension the choice
  // depends on): the remembered one when it is still among `candidates`, else each candidate is
  // timed with `time_ms` (milliseconds, lower wins; a candidate that throws is skipped) and the
  // fastest is remembered and saved. Throws std::invalid_argument for no candidates and
  // std::runtime_error when every candidate failed. Thread-safe; `time_ms` runs unlocked.
  std::string choose(const std::string& op, const std::string& shape,
                     std::span<const std::string> candidates,
                     const std::function<double(const std::string& variant)>& time_ms);

  // Every choice made or read, in the order they were made.
  std::vector<TunedChoice> choices() const;
  // How many choices came from the file.
  size_t loaded() const;
  // Why the file was not (fully) used or could not be written; empty when all went well.
  std::string last_error() const;
  const std::filesystem::path& path() const { return path_; }

  // The largest file read: a few thousand shapes are well under this.
  static constexpr uint64_t kMaxFileBytes = 4ull << 20;

 private:
  void load();
  void save_locked();

  std::string device_key_;
  std::filesystem::path path_;
  mutable std::mutex mutex_;
  std::map<std::string, TunedChoice> by_key_;  // op + " " + shape
  std::vector<std::string> order_;
  size_t loaded_ = 0;
  std::string last_error_;
};

// "variants-<device_cache_key>.json"
std::string variant_tuner_file_name(const DeviceInfo& info);

}  // namespace pvn3d
