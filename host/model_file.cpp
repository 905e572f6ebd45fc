#include "host/model_file.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "host/io/files.h"
#include "host/safetensors.h"

namespace pvn3d {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw ModelError(file + ": " + what);
}

json metadata_json(const SafetensorsFile& f, const std::string& key, const std::string& file) {
  auto it = f.metadata.find(key);
  if (it == f.metadata.end()) fail(file, "metadata field '" + key + "' is missing");
  try {
    return json::parse(it->second);
  } catch (const json::exception& e) {
    fail(file, "metadata field '" + key + "' is not valid JSON: " + e.what());
  }
}

template <typename T>
T field(const json& j, const std::string& key, const std::string& path, const std::string& file) {
  if (!j.is_object() || !j.contains(key))
    fail(file, "metadata field '" + path + key + "' is missing");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    fail(file, "metadata field '" + path + key + "' has the wrong type");
  }
}

// An int field, refused by name when it is not an integer or does not fit an int (nlohmann's
// get<int> would silently truncate 10^12 to a negative number).
int int_field(const json& j, const std::string& key, const std::string& path,
              const std::string& file) {
  if (!j.is_object() || !j.contains(key))
    fail(file, "metadata field '" + path + key + "' is missing");
  const json& v = j.at(key);
  if (!v.is_number_integer())
    fail(file, "metadata field '" + path + key + "' must be an integer, got " + v.dump());
  const bool fits = v.is_number_unsigned()
                        ? v.get<uint64_t>() <= INT_MAX
                        : v.get<int64_t>() >= INT_MIN && v.get<int64_t>() <= INT_MAX;
  if (!fits) fail(file, "metadata field '" + path + key + "' = " + v.dump() + " is out of range");
  return static_cast<int>(v.get<int64_t>());
}

Vec3 vec3(const json& j, const std::string& path, const std::string& file) {
  if (!j.is_array() || j.size() != 3) fail(file, "metadata field '" + path + "' must be [x, y, z]");
  Vec3 v{};
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) fail(file, "metadata field '" + path + "' must hold numbers");
    v[i] = j[i].get<float>();
    if (!std::isfinite(v[i])) fail(file, "metadata field '" + path + "' is not finite");
  }
  return v;
}

std::vector<ObjectInfo> parse_objects(const json& j, const std::string& file) {
  if (!j.is_array()) fail(file, "metadata field 'objects' must be a list");
  std::vector<ObjectInfo> objects;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string p = "objects[" + std::to_string(i) + "].";
    ObjectInfo o;
    o.name = field<std::string>(j[i], "name", p, file);
    const json kps = field<json>(j[i], "keypoints", p, file);
    if (!kps.is_array()) fail(file, "metadata field '" + p + "keypoints' must be a list");
    for (size_t k = 0; k < kps.size(); ++k)
      o.keypoints.push_back(vec3(kps[k], p + "keypoints[" + std::to_string(k) + "]", file));
    const json corners = field<json>(j[i], "corners", p, file);
    if (!corners.is_array() || corners.size() != 8)
      fail(file, "metadata field '" + p + "corners' must hold 8 points");
    for (size_t k = 0; k < 8; ++k)
      o.corners[k] = vec3(corners[k], p + "corners[" + std::to_string(k) + "]", file);
    o.center = vec3(field<json>(j[i], "center", p, file), p + "center", file);
    o.radius = field<float>(j[i], "radius", p, file);
    o.diameter = field<float>(j[i], "diameter", p, file);
    o.symmetric = field<bool>(j[i], "symmetric", p, file);
    if (j[i].contains("surface")) {
      const json& sf = j[i]["surface"];
      const std::string ps = p + "surface.";
      o.surface_area = field<float>(sf, "area", ps, file);
      const json pts = field<json>(sf, "points", ps, file),
                 nrm = field<json>(sf, "normals", ps, file);
      if (!pts.is_array() || !nrm.is_array() || pts.size() != nrm.size())
        fail(file, "metadata fields '" + ps + "points' and '" + ps +
                       "normals' must be lists of the same length");
      if (pts.size() > kMaxSurfacePointsInFile)
        fail(file, "metadata field '" + ps + "points' holds " + std::to_string(pts.size()) +
                       " points, more than " + std::to_string(kMaxSurfacePointsInFile));
      for (size_t k = 0; k < pts.size(); ++k) {
        o.surface_points.push_back(vec3(pts[k], ps + "points[" + std::to_string(k) + "]", file));
        o.surface_normals.push_back(vec3(nrm[k], ps + "normals[" + std::to_string(k) + "]", file));
      }
    }
    objects.push_back(std::move(o));
  }
  return objects;
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

json objects_json(const std::vector<ObjectInfo>& objects) {
  json list = json::array();
  for (const auto& o : objects) {
    json kps = json::array(), corners = json::array();
    for (const auto& k : o.keypoints)
      kps.push_back(k);
    for (const auto& c : o.corners)
      corners.push_back(c);
    json entry = {{"name", o.name},          {"keypoints", kps},   {"corners", corners},
                  {"center", o.center},      {"radius", o.radius}, {"diameter", o.diameter},
                  {"symmetric", o.symmetric}};
    if (!o.surface_points.empty())
      entry["surface"] = {
          {"area", o.surface_area}, {"points", o.surface_points}, {"normals", o.surface_normals}};
    list.push_back(std::move(entry));
  }
  return list;
}

}  // namespace

int64_t Model::parameter_count() const {
  int64_t n = 0;
  for (const auto& [key, t] : weights.tensors())
    n += static_cast<int64_t>(t.data.size());
  return n;
}

bool is_running_statistic(const std::string& key) {
  for (const char* suffix : {".running_mean", ".running_var", ".num_batches_tracked"}) {
    const std::string s = suffix;
    if (key.size() > s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0) return true;
  }
  return false;
}

int64_t Model::learned_parameter_count() const {
  int64_t n = 0;
  for (const auto& [key, t] : weights.tensors())
    if (!is_running_statistic(key)) n += static_cast<int64_t>(t.data.size());
  return n;
}

int max_points(const InputSpec& input) {
  return input.normals == NormalsMode::kSampled ? NetworkLimits::kMaxPointsSampledNormals
                                                : NetworkLimits::kMaxPoints;
}

std::string name_problem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.size() > kMaxNameBytes)
    return "is " + std::to_string(name.size()) + " bytes long, more than " +
           std::to_string(kMaxNameBytes);
  for (unsigned char c : name) {
    if (c < 0x20 || c == 0x7F) {
      char code[16];
      std::snprintf(code, sizeof code, "U+%04X", c);
      return std::string("holds a control character (") + code + ")";
    }
    if (c == '"' || c == '\\') return std::string("holds a ") + (c == '"' ? "quote" : "backslash");
  }
  return "";
}

std::string escaped_name(const std::string& name) {
  std::string out = "\"";
  for (unsigned char c : name) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7F) {
      char code[8];
      std::snprintf(code, sizeof code, "\\x%02X", c);
      out += code;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

std::vector<std::string> Model::problems() const {
  std::vector<std::string> p;
  try {
    config.validate();
  } catch (const std::exception& e) {
    p.push_back(e.what());
    return p;
  }
  const size_t n_cls = static_cast<size_t>(config.num_classes);
  if (classes.size() != n_cls)
    p.push_back("classes lists " + std::to_string(classes.size()) + " names but the network has " +
                std::to_string(n_cls) + " classes (background included)");
  if (objects.size() + 1 != n_cls)
    p.push_back("objects lists " + std::to_string(objects.size()) +
                " objects but the network has " + std::to_string(n_cls - 1) + " object classes");
  for (size_t i = 0; i < classes.size(); ++i) {
    const std::string why = name_problem(classes[i]);
    if (!why.empty())
      p.push_back("classes[" + std::to_string(i) + "] " + escaped_name(classes[i]) + " " + why +
                  " (names are printable text without quotes or backslashes)");
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    const ObjectInfo& o = objects[i];
    const std::string w = "objects[" + std::to_string(i) + "] (" + escaped_name(o.name) + ")";
    const std::string why = name_problem(o.name);
    if (!why.empty()) p.push_back(w + " name " + why);
    if (o.keypoints.size() != static_cast<size_t>(config.num_keypoints))
      p.push_back(w + " has " + std::to_string(o.keypoints.size()) +
                  " keypoints, the network votes for " + std::to_string(config.num_keypoints));
    if (!(o.radius > 0) || !std::isfinite(o.radius)) p.push_back(w + " radius must be positive");
    if (!(o.diameter > 0) || !std::isfinite(o.diameter))
      p.push_back(w + " diameter must be positive");
    if (o.radius > kMaxObjectSize || o.diameter > 2 * kMaxObjectSize)
      p.push_back(w + " radius " + number_text(o.radius) + " m, diameter " +
                  number_text(o.diameter) + " m: larger than a " +
                  std::to_string(static_cast<int>(kMaxObjectSize)) +
                  " m object (millimetres given as metres?)");
    // Keypoints and corners lie on or around the object: a keypoint of 1e30 m made the pose fit
    // return t = -3.6e28 m. Allow twice the diameter from the centre.
    const double reach = 2.0 * o.diameter;
    auto check_point = [&](const Vec3& v, const std::string& what) {
      double d2 = 0;  // in double: a float square of 1e30 would overflow
      for (int a = 0; a < 3; ++a)
        d2 += (double{v[a]} - o.center[a]) * (double{v[a]} - o.center[a]);
      const double d = std::sqrt(d2);
      if (!(d <= reach))
        p.push_back(w + " " + what + " lies " + number_text(d) +
                    " m from the centre, more than twice the diameter (" + number_text(o.diameter) +
                    " m): not a point of this object");
    };
    for (size_t k = 0; k < o.keypoints.size(); ++k)
      check_point(o.keypoints[k], "keypoint " + std::to_string(k));
    for (size_t k = 0; k < o.corners.size(); ++k)
      check_point(o.corners[k], "corner " + std::to_string(k));
    if (o.surface_points.size() != o.surface_normals.size())
      p.push_back(w + " has " + std::to_string(o.surface_points.size()) + " surface points but " +
                  std::to_string(o.surface_normals.size()) + " normals");
    // An area beyond 1000 diameter^2 (a sphere's is 3.1) is not this object's: metres and
    // millimetres mixed up, or garbage.
    if (!o.surface_points.empty() &&
        !(o.surface_area > 0 && o.surface_area <= 1000.0 * o.diameter * o.diameter))
      p.push_back(w + " surface.area " + number_text(o.surface_area) +
                  " m^2 must be positive and at most 1000 x diameter^2");
    for (size_t k = 0; k < o.surface_points.size(); ++k)
      check_point(o.surface_points[k], "surface point " + std::to_string(k));
    for (size_t k = 0; k < o.surface_normals.size(); ++k) {
      const Vec3& n = o.surface_normals[k];
      const double len = std::sqrt(double{n[0]} * n[0] + double{n[1]} * n[1] + double{n[2]} * n[2]);
      if (!(std::abs(len - 1.0) <= 1e-3)) {
        p.push_back(w + " surface normal " + std::to_string(k) + " has length " + number_text(len) +
                    ", not 1");
        break;  // one line is enough: a file with one bad normal usually has many
      }
    }
  }
  if (!(voting.bandwidth > 0) || !(voting.bandwidth <= kMaxObjectSize))
    p.push_back("voting.bandwidth must be positive and at most " +
                std::to_string(static_cast<int>(kMaxObjectSize)) + " m");
  const int64_t pixels = static_cast<int64_t>(config.width) * config.height;
  if (input.min_points < 1 || input.min_points > pixels)
    p.push_back("input.min_points = " + std::to_string(input.min_points) + " must be 1 to the " +
                std::to_string(pixels) + " pixels of the image");
  if (config.num_points > max_points(input))
    p.push_back("config.num_points = " + std::to_string(config.num_points) + " is more than the " +
                std::to_string(max_points(input)) +
                " points the sampled-points normals support (input.normals = sampled)");
  for (const std::string& m : weights.mismatches(expected_weights(config)))
    p.push_back("weights: " + m);
  return p;
}

Model parse_model(std::span<const std::byte> bytes, const std::string& file) {
  SafetensorsFile st;
  try {
    st = parse_safetensors(bytes, file);
  } catch (const SafetensorsError& e) {
    throw ModelError(e.what());
  }
  auto text = [&](const std::string& key) {
    auto it = st.metadata.find(key);
    if (it == st.metadata.end()) fail(file, "metadata field '" + key + "' is missing");
    return it->second;
  };
  if (text("format") != kModelFormat)
    fail(file, "metadata 'format' is '" + text("format") + "', not " + kModelFormat);
  if (text("format_version") != kModelFormatVersion)
    fail(file, "format version " + text("format_version") + " is not supported (this build reads " +
                   kModelFormatVersion + ")");

  Model m;
  try {
    m.config = NetworkConfig::from_json(metadata_json(st, "config", file));
  } catch (const std::invalid_argument& e) {
    fail(file, e.what());
  }
  const json classes = metadata_json(st, "classes", file);
  if (!classes.is_array()) fail(file, "metadata field 'classes' must be a list of names");
  for (const auto& c : classes) {
    if (!c.is_string()) fail(file, "metadata field 'classes' must be a list of names");
    m.classes.push_back(c.get<std::string>());
  }
  m.objects = parse_objects(metadata_json(st, "objects", file), file);

  const json input = metadata_json(st, "input", file);
  const std::string order = field<std::string>(input, "channel_order", "input.", file);
  if (order != "rgb" && order != "bgr") fail(file, "input.channel_order must be rgb or bgr");
  m.input.channel_order = order == "rgb" ? ChannelOrder::kRgb : ChannelOrder::kBgr;
  m.input.fill_depth_holes = field<bool>(input, "fill_depth_holes", "input.", file);
  const std::string normals = field<std::string>(input, "normals", "input.", file);
  if (normals != "full_cloud" && normals != "sampled")
    fail(file, "input.normals must be full_cloud or sampled");
  m.input.normals = normals == "full_cloud" ? NormalsMode::kFullCloud : NormalsMode::kSampled;
  m.input.min_points = int_field(input, "min_points", "input.", file);
  const json voting = metadata_json(st, "voting", file);
  m.voting.bandwidth = field<float>(voting, "bandwidth", "voting.", file);
  m.voting.use_center_filter = field<bool>(voting, "use_center_filter", "voting.", file);
  m.voting.refine_mask = field<bool>(voting, "refine_mask", "voting.", file);
  auto src = st.metadata.find("source");
  if (src != st.metadata.end()) m.source = src->second;

  for (const auto& t : st.tensors) {
    if (t.dtype != SafetensorsDType::kF32)
      fail(file, "tensor '" + t.name + "' is not F32; model weights are F32");
    m.weights.put(t.name, t.shape, t.to_f32());
  }
  const std::vector<std::string> problems = m.problems();
  if (!problems.empty()) {
    std::string msg = std::to_string(problems.size()) + " problem(s):";
    const size_t shown = std::min<size_t>(problems.size(), 20);
    for (size_t i = 0; i < shown; ++i)
      msg += "\n  " + problems[i];
    if (shown < problems.size())
      msg += "\n  ... and " + std::to_string(problems.size() - shown) + " more";
    fail(file, msg);
  }
  return m;
}

Model load_model(const std::string& path) {
  std::vector<std::byte> bytes;
  try {
    bytes = read_file_bytes(path);
  } catch (const SafetensorsError& e) {
    throw ModelError(e.what());
  }
  return parse_model(bytes, path);
}

std::vector<std::byte> serialize_model(const Model& m) {
  const std::vector<std::string> problems = m.problems();
  if (!problems.empty()) throw ModelError("cannot save an inconsistent model: " + problems.front());
  std::map<std::string, std::string> meta;
  meta["format"] = kModelFormat;
  meta["format_version"] = kModelFormatVersion;
  meta["config"] = m.config.to_json().dump();
  meta["classes"] = json(m.classes).dump();
  meta["objects"] = objects_json(m.objects).dump();
  meta["input"] =
      json{{"channel_order", m.input.channel_order == ChannelOrder::kRgb ? "rgb" : "bgr"},
           {"fill_depth_holes", m.input.fill_depth_holes},
           {"normals", m.input.normals == NormalsMode::kFullCloud ? "full_cloud" : "sampled"},
           {"min_points", m.input.min_points}}
          .dump();
  meta["voting"] = json{{"bandwidth", m.voting.bandwidth},
                        {"use_center_filter", m.voting.use_center_filter},
                        {"refine_mask", m.voting.refine_mask}}
                       .dump();
  meta["source"] = m.source;
  std::vector<SafetensorsOutput> tensors;
  for (const WeightSpec& s : expected_weights(m.config)) {
    if (!s.used) continue;
    const WeightTensor& t = m.weights.get(s.key, s.shape);
    tensors.push_back(
        {s.key, SafetensorsDType::kF32, t.shape, std::as_bytes(std::span<const float>(t.data))});
  }
  return write_safetensors(meta, tensors);
}

void save_model(const Model& m, const std::string& path) {
  const std::vector<std::byte> bytes = serialize_model(m);
  try {
    write_file_atomically(path, std::span<const uint8_t>(
                                    reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  } catch (const FileError& e) {
    throw ModelError(e.what());
  }
}

Model make_random_model(const NetworkConfig& config, uint32_t seed) {
  Model m;
  m.config = config;
  m.weights = random_weights(config, seed);
  m.classes.push_back("background");
  const float h = 0.05f;
  for (int c = 1; c < config.num_classes; ++c) {
    ObjectInfo o;
    o.name = "cube_" + std::to_string(c);
    int k = 0;
    for (float x : {-h, h})
      for (float y : {-h, h})
        for (float z : {-h, h})
          o.corners[k++] = {x, y, z};
    for (int i = 0; i < config.num_keypoints; ++i)
      o.keypoints.push_back(o.corners[i % 8]);
    o.center = {0, 0, 0};
    o.radius = h * std::sqrt(3.0f);
    o.diameter = 2 * o.radius;
    m.classes.push_back(o.name);
    m.objects.push_back(o);
  }
  m.source = "random weights (seed " + std::to_string(seed) + "), made by make_random_model";
  return m;
}

}  // namespace pvn3d
