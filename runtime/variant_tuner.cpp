#include "runtime/variant_tuner.h"

#include <algorithm>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "runtime/atomic_file.h"
#include "runtime/pipeline_cache_file.h"

namespace pvn3d {

namespace {

constexpr const char* kFormat = "pvn3d-vk variant choices";
constexpr int kVersion = 1;

std::string key_of(const std::string& op, const std::string& shape) {
  return op + " " + shape;
}

}  // namespace

std::string variant_tuner_file_name(const DeviceInfo& info) {
  return "variants-" + device_cache_key(info) + ".json";
}

VariantTuner::VariantTuner(const DeviceInfo& device, std::filesystem::path path)
    : device_key_(device_cache_key(device)), path_(std::move(path)) {
  if (!path_.empty()) load();
}

void VariantTuner::load() {
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) return;
  const auto refuse = [&](const std::string& why) { last_error_ = path_.string() + ": " + why; };
  if (!std::filesystem::is_regular_file(path_, ec)) return refuse("not a regular file");
  const uint64_t size = std::filesystem::file_size(path_, ec);
  if (ec || size > kMaxFileBytes)
    return refuse("size " + std::to_string(size) + " is more than " +
                  std::to_string(kMaxFileBytes) + " bytes");
  std::ifstream in(path_, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) return refuse("could not be read");
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return refuse("not JSON");
  if (j.value("format", "") != kFormat || j.value("version", 0) != kVersion)
    return refuse("not a variant choice file of version " + std::to_string(kVersion));
  if (j.value("device", "") != device_key_)
    return refuse("written for another device or driver build (" + j.value("device", "") + ")");
  const auto choices = j.find("choices");
  if (choices == j.end() || !choices->is_array()) return refuse("no \"choices\" array");
  for (const auto& c : *choices) {
    if (!c.is_object() || !c.contains("op") || !c.contains("shape") || !c.contains("variant") ||
        !c["op"].is_string() || !c["shape"].is_string() || !c["variant"].is_string()) {
      refuse("a choice without string op, shape and variant was skipped");
      continue;
    }
    TunedChoice t{c["op"].get<std::string>(),
                  c["shape"].get<std::string>(),
                  c["variant"].get<std::string>(),
                  {}};
    const std::string key = key_of(t.op, t.shape);
    if (!by_key_.count(key)) order_.push_back(key);
    by_key_[key] = std::move(t);
    ++loaded_;
  }
}

void VariantTuner::save_locked() {
  if (path_.empty()) return;
  nlohmann::json choices = nlohmann::json::array();
  for (const std::string& key : order_) {
    const TunedChoice& c = by_key_.at(key);
    nlohmann::json entry = {{"op", c.op}, {"shape", c.shape}, {"variant", c.variant}};
    if (!c.ms.empty()) entry["ms"] = c.ms;
    choices.push_back(std::move(entry));
  }
  const nlohmann::json j = {
      {"format", kFormat}, {"version", kVersion}, {"device", device_key_}, {"choices", choices}};
  const std::string why = write_file_atomically(path_, j.dump(1) + "\n");
  if (!why.empty()) last_error_ = why;
}

std::string VariantTuner::choose(const std::string& op, const std::string& shape,
                                 std::span<const std::string> candidates,
                                 const std::function<double(const std::string&)>& time_ms) {
  if (candidates.empty())
    throw std::invalid_argument("variant tuner: no candidates for " + key_of(op, shape));
  const std::string key = key_of(op, shape);
  {
    const std::lock_guard lock(mutex_);
    const auto it = by_key_.find(key);
    if (it != by_key_.end()) {
      if (std::find(candidates.begin(), candidates.end(), it->second.variant) != candidates.end())
        return it->second.variant;
      last_error_ = path_.string() + ": " + key + " names variant '" + it->second.variant +
                    "', which is not a candidate any more; measured again";
    }
  }
  // Timed without the lock: timing runs plans on the device, which may take a while, and two
  // threads measuring the same shape only cost time.
  TunedChoice c{op, shape, "", {}};
  double best = std::numeric_limits<double>::infinity();
  std::string failures;
  for (const std::string& v : candidates) {
    double ms;
    try {
      ms = time_ms(v);
    } catch (const std::exception& e) {
      failures += (failures.empty() ? "" : "; ") + v + ": " + e.what();
      continue;
    }
    c.ms[v] = ms;
    if (ms < best) {
      best = ms;
      c.variant = v;
    }
  }
  if (c.variant.empty())
    throw std::runtime_error("variant tuner: every candidate for " + key + " failed (" + failures +
                             ")");
  const std::lock_guard lock(mutex_);
  if (!by_key_.count(key)) order_.push_back(key);
  by_key_[key] = c;
  save_locked();
  return c.variant;
}

std::vector<TunedChoice> VariantTuner::choices() const {
  const std::lock_guard lock(mutex_);
  std::vector<TunedChoice> out;
  for (const std::string& key : order_)
    out.push_back(by_key_.at(key));
  return out;
}

size_t VariantTuner::loaded() const {
  const std::lock_guard lock(mutex_);
  return loaded_;
}

std::string VariantTuner::last_error() const {
  const std::lock_guard lock(mutex_);
  return last_error_;
}

}  // namespace pvn3d
