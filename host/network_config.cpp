#include "host/network_config.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>
#include <type_traits>

namespace pvn3d {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("network config: " + what);
}

void require_widths(const std::vector<int>& widths, const std::string& field) {
  require(!widths.empty(), field + " is empty");
  require(widths.size() <= static_cast<size_t>(NetworkLimits::kMaxListLength),
          field + " has " + std::to_string(widths.size()) + " entries, more than the " +
              std::to_string(NetworkLimits::kMaxListLength) + " pvn3d supports");
  for (size_t i = 0; i < widths.size(); ++i) {
    require(widths[i] > 0, field + "[" + std::to_string(i) + "] = " + std::to_string(widths[i]) +
                               " is not a positive width");
    require(widths[i] <= NetworkLimits::kMaxWidth,
            field + "[" + std::to_string(i) + "] = " + std::to_string(widths[i]) +
                " is wider than the " + std::to_string(NetworkLimits::kMaxWidth) +
                " channels pvn3d supports");
  }
}

// An int, refused by name when the JSON value is not an integer or does not fit an int
// (nlohmann's get<int> would silently truncate 10^12).
int checked_int(const nlohmann::json& v, const std::string& field) {
  if (!v.is_number_integer())
    throw std::invalid_argument("network config: field '" + field + "' must be an integer, got " +
                                v.dump());
  const bool fits = v.is_number_unsigned()
                        ? v.get<uint64_t>() <= static_cast<uint64_t>(INT_MAX)
                        : v.get<int64_t>() >= INT_MIN && v.get<int64_t>() <= INT_MAX;
  if (!fits)
    throw std::invalid_argument("network config: field '" + field + "' = " + v.dump() +
                                " is out of range");
  return static_cast<int>(v.get<int64_t>());
}

template <typename T>
T convert(const nlohmann::json& v, const std::string& field) {
  if constexpr (std::is_same_v<T, int>) {
    return checked_int(v, field);
  } else if constexpr (std::is_same_v<T, std::vector<int>> ||
                       std::is_same_v<T, std::array<int, 3>> ||
                       std::is_same_v<T, std::array<int, 4>>) {
    if (!v.is_array())
      throw std::invalid_argument("network config: field '" + field + "' must be a list");
    T out{};
    if constexpr (std::is_same_v<T, std::vector<int>>) {
      out.resize(v.size());
    } else if (v.size() != out.size()) {
      throw std::invalid_argument("network config: field '" + field + "' must hold " +
                                  std::to_string(out.size()) + " integers");
    }
    for (size_t i = 0; i < v.size(); ++i)
      out[i] = checked_int(v[i], field + "[" + std::to_string(i) + "]");
    return out;
  } else if constexpr (std::is_same_v<T, std::vector<std::vector<int>>>) {
    if (!v.is_array())
      throw std::invalid_argument("network config: field '" + field + "' must be a list");
    T out;
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(convert<std::vector<int>>(v[i], field + "[" + std::to_string(i) + "]"));
    return out;
  } else {
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
      throw std::invalid_argument("network config: field '" + field + "' has the wrong type");
    }
  }
}

template <typename T>
T get(const nlohmann::json& j, const std::string& key, const std::string& path) {
  if (!j.is_object() || !j.contains(key))
    throw std::invalid_argument("network config: missing field '" + path + key + "'");
  return convert<T>(j.at(key), path + key);
}

void require_at_most(int v, int limit, const std::string& field) {
  require(v <= limit, field + " = " + std::to_string(v) + " is more than the " +
                          std::to_string(limit) + " pvn3d supports");
}

}  // namespace

int SaConfig::out_channels() const {
  int c = 0;
  for (const auto& s : scales)
    c += s.mlp.empty() ? 0 : s.mlp.back();
  return c;
}

int PointNetConfig::fp_in_channels(size_t i) const {
  // FP[3] interpolates SA4's features onto SA3's points, skip = SA3's features; FP[i] for i < 3
  // interpolates FP[i+1]'s output; FP[0]'s skip is the raw input features.
  const int interpolated = i + 1 < fp.size() ? fp[i + 1].back() : sa.back().out_channels();
  const int skip = i == 0 ? input_features : sa[i - 1].out_channels();
  return interpolated + skip;
}

int PointNetConfig::out_channels() const {
  return fp.front().back();
}

int NetworkConfig::fused_channels() const {
  const int feat1 = rgb_feature_channels() + point_feature_channels();
  return feat1 + 2 * fusion.conv2 + fusion.conv4;
}

NetworkConfig NetworkConfig::full(int num_classes) {
  NetworkConfig c;
  c.name = "full";
  c.num_classes = num_classes;
  c.pointnet.input_features = 6;
  c.pointnet.sa = {
      {2048, {{0.0175f, 16, {16, 16, 32}}, {0.025f, 32, {32, 32, 64}}}},
      {1024, {{0.025f, 16, {64, 64, 128}}, {0.05f, 32, {64, 96, 128}}}},
      {512, {{0.05f, 16, {128, 196, 256}}, {0.1f, 32, {128, 196, 256}}}},
      {128, {{0.1f, 16, {256, 256, 512}}, {0.2f, 32, {256, 384, 512}}}},
  };
  c.pointnet.fp = {{128, 128}, {256, 256}, {512, 512}, {512, 512}};
  c.validate();
  return c;
}

NetworkConfig NetworkConfig::tiny(int num_classes) {
  NetworkConfig c;
  c.name = "tiny";
  c.height = 48;
  c.width = 64;
  c.num_points = 512;
  c.num_classes = num_classes;
  c.resnet.stem = 8;
  c.resnet.widths = {8, 16, 16, 32};
  c.psp.bottleneck = 64;
  c.psp.up = {32, 16, 16};
  c.psp.embedding = 16;
  // Radii suit a cloud of about 0.2 m across (tests place points in a box of that size).
  c.pointnet.sa = {
      {128, {{0.02f, 8, {8, 8, 16}}, {0.04f, 16, {8, 8, 16}}}},
      {64, {{0.04f, 8, {16, 16, 24}}, {0.06f, 16, {16, 16, 24}}}},
      {32, {{0.06f, 8, {24, 24, 32}}, {0.1f, 16, {24, 32, 32}}}},
      {16, {{0.1f, 8, {32, 32, 48}}, {0.2f, 16, {32, 32, 48}}}},
  };
  c.pointnet.fp = {{16, 16}, {24, 24}, {32, 32}, {32, 32}};
  c.fusion = {32, 64, 128};
  c.heads.seg = {128, 64, 16};
  c.heads.kp = {128, 64, 32};
  c.heads.ctr = {128, 64, 16};
  c.validate();
  return c;
}

NetworkConfig NetworkConfig::compact(int num_classes) {
  NetworkConfig c;
  c.name = "compact";
  c.height = 120;
  c.width = 160;
  c.num_points = 1024;
  c.num_classes = num_classes;
  c.resnet.stem = 16;
  c.resnet.widths = {16, 32, 64, 128};
  c.psp.bottleneck = 128;
  c.psp.up = {64, 32, 16};
  c.psp.embedding = 32;
  // Radii suit `pvn3d synth` scenes (objects of 0.1-0.25 m seen from 0.5-1.2 m): SA1 keeps a
  // quarter of the points, about twice the official spacing, so its radii are about twice.
  c.pointnet.sa = {
      {256, {{0.035f, 8, {16, 16, 32}}, {0.05f, 16, {16, 16, 32}}}},
      {128, {{0.05f, 8, {32, 32, 64}}, {0.1f, 16, {32, 48, 64}}}},
      {64, {{0.1f, 8, {64, 64, 128}}, {0.2f, 16, {64, 64, 128}}}},
      {16, {{0.2f, 8, {128, 128, 256}}, {0.4f, 16, {128, 128, 256}}}},
  };
  c.pointnet.fp = {{64, 64}, {128, 128}, {128, 128}, {256, 256}};
  c.fusion = {64, 128, 256};
  c.heads.seg = {256, 128, 64};
  c.heads.kp = {256, 128, 128};
  c.heads.ctr = {256, 128, 64};
  c.validate();
  return c;
}

NetworkConfig NetworkConfig::named(const std::string& name, int num_classes) {
  if (name == "full") return num_classes > 0 ? full(num_classes) : full();
  if (name == "tiny") return num_classes > 0 ? tiny(num_classes) : tiny();
  if (name == "compact") return num_classes > 0 ? compact(num_classes) : compact();
  throw std::invalid_argument("unknown configuration '" + name + "' (known: full, tiny, compact)");
}

void NetworkConfig::validate() const {
  using L = NetworkLimits;
  require(!name.empty(), "name is empty");
  require(name.size() <= 64, "name is longer than 64 characters");
  // Checked first: everything else may be sized by the image (the width x height sampling order).
  require(height > 0 && width > 0 && height <= L::kMaxImageSide && width <= L::kMaxImageSide,
          "image " + std::to_string(width) + " x " + std::to_string(height) +
              " (width x height) must be 1 to " + std::to_string(L::kMaxImageSide) +
              " pixels per side");
  require(height % 8 == 0 && width % 8 == 0,
          "image " + std::to_string(height) + " x " + std::to_string(width) +
              " must be positive multiples of 8 (the RGB branch has output stride 8)");
  require(num_classes >= 2, "num_classes = " + std::to_string(num_classes) +
                                " must count the background and at least one object");
  require_at_most(num_classes, L::kMaxClasses, "num_classes");
  require(num_keypoints >= 1, "num_keypoints must be at least 1");
  require_at_most(num_keypoints, L::kMaxKeypoints, "num_keypoints");
  require(num_points >= 1, "num_points must be at least 1");
  require_at_most(num_points, L::kMaxPoints, "num_points");
  // The point cloud's rows (xyz, then colour and normals) are bound as texel buffers at offsets of
  // whole rows, which must be 16-byte aligned on every device.
  require(num_points % 4 == 0, "num_points = " + std::to_string(num_points) +
                                   " must be a multiple of 4 (the point cloud's rows are bound "
                                   "at 16-byte aligned offsets)");
  require(resnet.stem > 0, "resnet.stem must be positive");
  require_at_most(resnet.stem, L::kMaxWidth, "resnet.stem");
  for (int i = 0; i < 4; ++i) {
    const std::string k = "[" + std::to_string(i) + "]";
    require(resnet.widths[i] > 0, "resnet.widths" + k + " must be positive");
    require(resnet.blocks[i] > 0, "resnet.blocks" + k + " must be positive");
    require_at_most(resnet.widths[i], L::kMaxWidth, "resnet.widths" + k);
    require_at_most(resnet.blocks[i], L::kMaxBlocks, "resnet.blocks" + k);
  }
  require_widths(psp.pool_sizes, "psp.pool_sizes");
  for (size_t i = 0; i < psp.pool_sizes.size(); ++i)
    require_at_most(psp.pool_sizes[i], L::kMaxPoolSize,
                    "psp.pool_sizes[" + std::to_string(i) + "]");
  require(psp.bottleneck > 0 && psp.embedding > 0, "psp widths must be positive");
  require_at_most(psp.bottleneck, L::kMaxWidth, "psp.bottleneck");
  require_at_most(psp.embedding, L::kMaxWidth, "psp.embedding");
  for (int i = 0; i < 3; ++i) {
    require(psp.up[i] > 0, "psp.up must be positive");
    require_at_most(psp.up[i], L::kMaxWidth, "psp.up[" + std::to_string(i) + "]");
  }
  require(pointnet.input_features >= 0, "pointnet.input_features must not be negative");
  require_at_most(pointnet.input_features, L::kMaxWidth, "pointnet.input_features");
  require(pointnet.sa.size() == 4, "pointnet.sa must have 4 levels");
  require(pointnet.fp.size() == 4, "pointnet.fp must have 4 levels");
  int prev = num_points;
  for (size_t i = 0; i < pointnet.sa.size(); ++i) {
    const SaConfig& sa = pointnet.sa[i];
    const std::string f = "pointnet.sa[" + std::to_string(i) + "]";
    require(sa.npoint >= 1 && sa.npoint <= prev, f + ".npoint = " + std::to_string(sa.npoint) +
                                                     " must be in 1.." + std::to_string(prev));
    prev = sa.npoint;
    require(!sa.scales.empty(), f + ".scales is empty");
    require(sa.scales.size() <= static_cast<size_t>(L::kMaxListLength),
            f + ".scales has more than " + std::to_string(L::kMaxListLength) + " entries");
    for (size_t s = 0; s < sa.scales.size(); ++s) {
      const std::string fs = f + ".scales[" + std::to_string(s) + "]";
      require(sa.scales[s].radius > 0 && sa.scales[s].radius <= L::kMaxRadius,
              fs + ".radius must be positive and at most 100 m");
      require(sa.scales[s].nsample >= 1, fs + ".nsample must be at least 1");
      require_at_most(sa.scales[s].nsample, L::kMaxNeighbours, fs + ".nsample");
      require_widths(sa.scales[s].mlp, fs + ".mlp");
    }
  }
  for (size_t i = 0; i < pointnet.fp.size(); ++i)
    require_widths(pointnet.fp[i], "pointnet.fp[" + std::to_string(i) + "]");
  require(fusion.conv2 > 0 && fusion.conv3 > 0 && fusion.conv4 > 0,
          "fusion widths must be positive");
  require_at_most(std::max({fusion.conv2, fusion.conv3, fusion.conv4}), L::kMaxWidth,
                  "the widest fusion layer");
  require_widths(heads.seg, "heads.seg");
  require_widths(heads.kp, "heads.kp");
  require_widths(heads.ctr, "heads.ctr");
}

nlohmann::json NetworkConfig::to_json() const {
  nlohmann::json sa = nlohmann::json::array();
  for (const auto& level : pointnet.sa) {
    nlohmann::json scales = nlohmann::json::array();
    for (const auto& s : level.scales)
      scales.push_back({{"radius", s.radius}, {"nsample", s.nsample}, {"mlp", s.mlp}});
    sa.push_back({{"npoint", level.npoint}, {"scales", scales}});
  }
  return {
      {"name", name},
      {"height", height},
      {"width", width},
      {"num_points", num_points},
      {"num_classes", num_classes},
      {"num_keypoints", num_keypoints},
      {"resnet", {{"stem", resnet.stem}, {"widths", resnet.widths}, {"blocks", resnet.blocks}}},
      {"psp",
       {{"pool_sizes", psp.pool_sizes},
        {"bottleneck", psp.bottleneck},
        {"up", psp.up},
        {"embedding", psp.embedding}}},
      {"pointnet", {{"input_features", pointnet.input_features}, {"sa", sa}, {"fp", pointnet.fp}}},
      {"fusion", {{"conv2", fusion.conv2}, {"conv3", fusion.conv3}, {"conv4", fusion.conv4}}},
      {"heads", {{"seg", heads.seg}, {"kp", heads.kp}, {"ctr", heads.ctr}}},
  };
}

NetworkConfig NetworkConfig::from_json(const nlohmann::json& j) {
  NetworkConfig c;
  c.name = get<std::string>(j, "name", "");
  c.height = get<int>(j, "height", "");
  c.width = get<int>(j, "width", "");
  c.num_points = get<int>(j, "num_points", "");
  c.num_classes = get<int>(j, "num_classes", "");
  c.num_keypoints = get<int>(j, "num_keypoints", "");
  const auto r = get<nlohmann::json>(j, "resnet", "");
  c.resnet.stem = get<int>(r, "stem", "resnet.");
  c.resnet.widths = get<std::array<int, 4>>(r, "widths", "resnet.");
  c.resnet.blocks = get<std::array<int, 4>>(r, "blocks", "resnet.");
  const auto p = get<nlohmann::json>(j, "psp", "");
  c.psp.pool_sizes = get<std::vector<int>>(p, "pool_sizes", "psp.");
  c.psp.bottleneck = get<int>(p, "bottleneck", "psp.");
  c.psp.up = get<std::array<int, 3>>(p, "up", "psp.");
  c.psp.embedding = get<int>(p, "embedding", "psp.");
  const auto pn = get<nlohmann::json>(j, "pointnet", "");
  c.pointnet.input_features = get<int>(pn, "input_features", "pointnet.");
  c.pointnet.sa.clear();
  const auto sa = get<nlohmann::json>(pn, "sa", "pointnet.");
  if (!sa.is_array()) throw std::invalid_argument("network config: pointnet.sa must be a list");
  for (size_t i = 0; i < sa.size(); ++i) {
    const std::string path = "pointnet.sa[" + std::to_string(i) + "].";
    SaConfig level;
    level.npoint = get<int>(sa[i], "npoint", path);
    const auto scales = get<nlohmann::json>(sa[i], "scales", path);
    if (!scales.is_array())
      throw std::invalid_argument("network config: " + path + "scales must be a list");
    for (size_t s = 0; s < scales.size(); ++s) {
      const std::string sp = path + "scales[" + std::to_string(s) + "].";
      const float radius = get<float>(scales[s], "radius", sp);
      level.scales.push_back({std::isfinite(radius) ? radius : -1.0f,
                              get<int>(scales[s], "nsample", sp),
                              get<std::vector<int>>(scales[s], "mlp", sp)});
    }
    c.pointnet.sa.push_back(level);
  }
  c.pointnet.fp = get<std::vector<std::vector<int>>>(pn, "fp", "pointnet.");
  const auto f = get<nlohmann::json>(j, "fusion", "");
  c.fusion = {get<int>(f, "conv2", "fusion."), get<int>(f, "conv3", "fusion."),
              get<int>(f, "conv4", "fusion.")};
  const auto h = get<nlohmann::json>(j, "heads", "");
  c.heads = {get<std::vector<int>>(h, "seg", "heads."), get<std::vector<int>>(h, "kp", "heads."),
             get<std::vector<int>>(h, "ctr", "heads.")};
  c.validate();
  return c;
}

}  // namespace pvn3d
