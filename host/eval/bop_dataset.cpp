#include "host/eval/bop_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <Eigen/LU>

#include "host/io/file_error.h"
#include "host/io/json_fields.h"

namespace fs = std::filesystem;

namespace pvn3d::bop {

namespace {

constexpr long long kMaxCount = 1LL << 40;

std::string existing_image(const fs::path& dir, int im_id) {
  for (const char* ext : {".png", ".jpg", ".jpeg", ".tif"}) {
    const fs::path p = dir / (bop_id(im_id) + ext);
    if (fs::exists(p)) return p.string();
  }
  return {};
}

std::array<int, 4> read_bbox(const nlohmann::json& v, const std::string& where,
                             const std::string& key) {
  const auto b = json_numbers(v, 4, where, key);
  std::array<int, 4> out{};
  for (int i = 0; i < 4; ++i) {
    if (b[i] != std::floor(b[i])) {
      throw FileError(where, "'" + key + "': expected integers, got " + v.dump());
    }
    out[i] = static_cast<int>(b[i]);
  }
  // BOP writes [-1, -1, -1, -1] for an instance with no visible pixel; any other negative size
  // is wrong.
  if ((out[2] < 0 || out[3] < 0) && out != std::array<int, 4>{-1, -1, -1, -1}) {
    throw FileError(where, "'" + key + "': negative width or height in " + v.dump());
  }
  return out;
}

Camera read_camera(const nlohmann::json& v, const std::string& where) {
  Camera c;
  c.K = json_matrix3(json_field(v, "cam_K", where), where, "cam_K");
  if (c.K(0, 0) <= 0 || c.K(1, 1) <= 0 || c.K(2, 2) != 1 || c.K(1, 0) != 0 || c.K(2, 0) != 0 ||
      c.K(2, 1) != 0) {
    throw FileError(where, "'cam_K': not a pinhole matrix (fx, fy > 0, last row 0 0 1)");
  }
  if (v.contains("depth_scale")) {
    c.depth_scale = json_number(v["depth_scale"], where, "depth_scale");
    if (c.depth_scale <= 0) {
      throw FileError(where, "'depth_scale': must be > 0");
    }
  }
  const bool has_r = v.contains("cam_R_w2c"), has_t = v.contains("cam_t_w2c");
  if (has_r != has_t) {
    throw FileError(where, "'cam_R_w2c' and 'cam_t_w2c' must come together");
  }
  if (has_r) {
    c.has_world = true;
    c.R_w2c = json_matrix3(v["cam_R_w2c"], where, "cam_R_w2c");
    c.t_w2c_mm = json_vector3(v["cam_t_w2c"], where, "cam_t_w2c");
  }
  return c;
}

void check_rotation(const Eigen::Matrix3d& R, const std::string& where, const std::string& key) {
  // BOP writes rotations with 6-8 significant digits; a matrix much further from orthonormal
  // than rounding explains (or a reflection) is not a rotation.
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(err < 1e-3) || R.determinant() < 0) {
    throw FileError(where, "'" + key + "': not a rotation matrix");
  }
}

}  // namespace

std::string bop_id(int id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", id);
  return buf;
}

std::string Frame::mask_visib_path(size_t gt_index) const {
  return (fs::path(scene_dir) / "mask_visib" /
          (bop_id(im_id) + "_" + bop_id(static_cast<int>(gt_index)) + ".png"))
      .string();
}

std::map<int, ObjectInfo> read_models_info(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  if (!j.is_object()) throw FileError(path, "expected an object keyed by object id");
  std::map<int, ObjectInfo> out;
  for (const auto& [key, v] : j.items()) {
    const int id = json_id_key(key, path);
    const std::string where = path + ": object " + key;
    ObjectInfo o;
    o.obj_id = id;
    o.diameter_mm = json_number(json_field(v, "diameter", where), where, "diameter");
    if (o.diameter_mm <= 0) throw FileError(where, "'diameter': must be > 0");
    int extent_fields = 0;
    for (const char* f : {"min_x", "min_y", "min_z", "size_x", "size_y", "size_z"})
      extent_fields += v.contains(f) ? 1 : 0;
    if (extent_fields != 0 && extent_fields != 6) {
      throw FileError(where, "min_x/y/z and size_x/y/z must all be present or none");
    }
    if (extent_fields == 6) {
      o.has_extent = true;
      const char* mins[] = {"min_x", "min_y", "min_z"};
      const char* sizes[] = {"size_x", "size_y", "size_z"};
      for (int a = 0; a < 3; ++a) {
        o.min_mm[a] = json_number(v[mins[a]], where, mins[a]);
        o.size_mm[a] = json_number(v[sizes[a]], where, sizes[a]);
        if (o.size_mm[a] < 0) throw FileError(where, std::string("'") + sizes[a] + "': negative");
      }
    }
    if (v.contains("symmetries_discrete")) {
      const auto& list = v["symmetries_discrete"];
      if (!list.is_array()) {
        throw FileError(where, "'symmetries_discrete': expected a list");
      }
      for (size_t s = 0; s < list.size(); ++s) {
        const std::string k = "symmetries_discrete[" + std::to_string(s) + "]";
        const auto m = json_numbers(list[s], 16, where, k);
        Eigen::Matrix4d T;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c)
            T(r, c) = m[4 * r + c];
        check_rotation(T.topLeftCorner<3, 3>(), where, k);
        o.symmetries_discrete.push_back(T);
      }
    }
    if (v.contains("symmetries_continuous")) {
      const auto& list = v["symmetries_continuous"];
      if (!list.is_array()) {
        throw FileError(where, "'symmetries_continuous': expected a list");
      }
      for (size_t s = 0; s < list.size(); ++s) {
        const std::string w = where + ", symmetries_continuous[" + std::to_string(s) + "]";
        ContinuousSymmetry c;
        c.axis = json_vector3(json_field(list[s], "axis", w), w, "axis");
        c.offset_mm = json_vector3(json_field(list[s], "offset", w), w, "offset");
        if (c.axis.norm() == 0) throw FileError(w, "'axis': zero vector");
        o.symmetries_continuous.push_back(c);
      }
    }
    out[id] = o;
  }
  return out;
}

Scene read_scene(const std::string& scene_dir, int scene_id) {
  Scene scene;
  scene.scene_id = scene_id;
  scene.dir = scene_dir;
  const fs::path dir(scene_dir);
  const std::string cam_path = (dir / "scene_camera.json").string();
  if (!fs::exists(cam_path)) throw FileError(cam_path, "missing (required per scene)");
  const nlohmann::json cams = read_json_file(cam_path);
  if (!cams.is_object()) throw FileError(cam_path, "expected an object keyed by image id");
  std::map<int, Frame> frames;
  for (const auto& [key, v] : cams.items()) {
    Frame f;
    f.scene_id = scene_id;
    f.im_id = json_id_key(key, cam_path);
    f.scene_dir = scene_dir;
    f.camera = read_camera(v, cam_path + ": image " + key);
    frames[f.im_id] = std::move(f);
  }

  const std::string gt_path = (dir / "scene_gt.json").string();
  if (fs::exists(gt_path)) {
    scene.has_gt = true;
    const nlohmann::json gts = read_json_file(gt_path);
    if (!gts.is_object()) throw FileError(gt_path, "expected an object keyed by image id");
    for (const auto& [key, list] : gts.items()) {
      const int im = json_id_key(key, gt_path);
      auto it = frames.find(im);
      if (it == frames.end()) {
        throw FileError(gt_path, "image " + key + " is not in scene_camera.json");
      }
      if (!list.is_array()) {
        throw FileError(gt_path, "image " + key + ": expected a list of instances");
      }
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string where = gt_path + ": image " + key + ", instance " + std::to_string(i);
        GtInstance g;
        g.obj_id = static_cast<int>(
            json_integer(json_field(list[i], "obj_id", where), where, "obj_id", 0, 1 << 30));
        g.R_m2c = json_matrix3(json_field(list[i], "cam_R_m2c", where), where, "cam_R_m2c");
        check_rotation(g.R_m2c, where, "cam_R_m2c");
        g.t_m2c_mm = json_vector3(json_field(list[i], "cam_t_m2c", where), where, "cam_t_m2c");
        it->second.gt.push_back(g);
      }
    }
  }

  const std::string info_path = (dir / "scene_gt_info.json").string();
  if (fs::exists(info_path)) {
    if (!scene.has_gt) {
      throw FileError(info_path, "present without scene_gt.json");
    }
    scene.has_gt_info = true;
    const nlohmann::json infos = read_json_file(info_path);
    if (!infos.is_object()) {
      throw FileError(info_path, "expected an object keyed by image id");
    }
    for (const auto& [key, list] : infos.items()) {
      const int im = json_id_key(key, info_path);
      auto it = frames.find(im);
      if (it == frames.end()) {
        throw FileError(info_path, "image " + key + " is not in scene_camera.json");
      }
      if (!list.is_array() || list.size() != it->second.gt.size()) {
        throw FileError(info_path, "image " + key + ": expected a list of " +
                                       std::to_string(it->second.gt.size()) +
                                       " entries (one per scene_gt.json instance)");
      }
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string where = info_path + ": image " + key + ", instance " + std::to_string(i);
        GtInfo g;
        g.bbox_obj = read_bbox(json_field(list[i], "bbox_obj", where), where, "bbox_obj");
        g.bbox_visib = read_bbox(json_field(list[i], "bbox_visib", where), where, "bbox_visib");
        // A named reference: clang before 16 cannot capture the structured binding `list`.
        const nlohmann::json& entry = list[i];
        auto count = [&](const char* k) {
          return json_integer(json_field(entry, k, where), where, k, 0, kMaxCount);
        };
        g.px_count_all = count("px_count_all");
        g.px_count_valid = count("px_count_valid");
        g.px_count_visib = count("px_count_visib");
        g.visib_fract =
            json_number(json_field(list[i], "visib_fract", where), where, "visib_fract");
        if (g.visib_fract < 0 || g.visib_fract > 1) {
          throw FileError(where, "'visib_fract': outside [0, 1]");
        }
        it->second.gt_info.push_back(g);
      }
    }
    for (const auto& [im, f] : frames) {
      if (f.gt_info.size() != f.gt.size()) {
        throw FileError(info_path, "image " + std::to_string(im) + " is missing");
      }
    }
  }

  const fs::path rgb_dir = fs::exists(dir / "rgb") ? dir / "rgb" : dir / "gray";
  for (auto& [im, f] : frames) {
    f.rgb_path = existing_image(rgb_dir, im);
    f.depth_path = existing_image(dir / "depth", im);
    scene.frames.push_back(std::move(f));
  }
  return scene;
}

Dataset Dataset::open(const std::string& root, const std::string& split,
                      const std::string& models) {
  Dataset d;
  d.root_ = root;
  d.split_ = split;
  const fs::path r(root);
  if (!fs::is_directory(r)) throw FileError(root, "not a directory");
  std::string mdir;
  if (!models.empty()) {
    mdir = (r / models).string();
    if (!fs::is_directory(mdir)) throw FileError(mdir, "no such model folder");
  } else if (fs::is_directory(r / "models_eval")) {
    mdir = (r / "models_eval").string();
  } else if (fs::is_directory(r / "models")) {
    mdir = (r / "models").string();
  }
  d.models_dir_ = mdir;
  if (!mdir.empty() && fs::exists(fs::path(mdir) / "models_info.json")) {
    d.objects_ = read_models_info((fs::path(mdir) / "models_info.json").string());
  }
  const fs::path cam = r / "camera.json";
  if (fs::exists(cam)) {
    const nlohmann::json c = read_json_file(cam.string());
    const std::string where = cam.string();
    if (c.contains("width")) {
      d.width_ = static_cast<int>(json_integer(c["width"], where, "width", 1, 1 << 16));
      d.height_ = static_cast<int>(
          json_integer(json_field(c, "height", where), where, "height", 1, 1 << 16));
    }
  }
  const fs::path info = r / "dataset_info.json";
  if (fs::exists(info)) {
    const std::string where = info.string();
    const nlohmann::json j = read_json_file(where);
    if (j.is_object() && j.contains("objects")) {
      const auto& list = j["objects"];
      if (!list.is_array()) throw FileError(where, "'objects': expected a list");
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string w = where + ": objects[" + std::to_string(i) + "]";
        const int id = static_cast<int>(
            json_integer(json_field(list[i], "obj_id", w), w, "obj_id", 0, 1 << 30));
        const auto& name = json_field(list[i], "name", w);
        if (!name.is_string()) throw FileError(w, "'name': expected a string");
        d.names_[id] = name.get<std::string>();
      }
    }
  }
  const fs::path sdir = r / split;
  if (!fs::is_directory(sdir)) throw FileError(sdir.string(), "no such split folder");
  std::vector<std::pair<int, std::string>> found;
  for (const auto& entry : fs::directory_iterator(sdir)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.size() != 6 ||
        !std::all_of(name.begin(), name.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
      continue;  // not a scene folder (BOP scene folders are 6 digits)
    }
    found.emplace_back(std::stoi(name), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  for (const auto& [id, path] : found)
    d.scenes_.push_back(read_scene(path, id));
  return d;
}

size_t Dataset::frame_count() const {
  size_t n = 0;
  for (const auto& s : scenes_)
    n += s.frames.size();
  return n;
}

std::string Dataset::model_path(int obj_id) const {
  if (models_dir_.empty()) throw FileError(root_, "no models folder");
  return (fs::path(models_dir_) / ("obj_" + bop_id(obj_id) + ".ply")).string();
}

void Dataset::check_size(const std::string& path, int w, int h) const {
  if (width_ > 0 && (w != width_ || h != height_)) {
    throw FileError(path, "image is " + std::to_string(w) + "x" + std::to_string(h) +
                              ", camera.json says " + std::to_string(width_) + "x" +
                              std::to_string(height_));
  }
}

Image8 Dataset::load_rgb(const Frame& frame) const {
  if (frame.rgb_path.empty()) {
    throw FileError(frame.scene_dir, "no rgb/ image for image " + std::to_string(frame.im_id));
  }
  Image8 img = read_image8(frame.rgb_path, 3);
  check_size(frame.rgb_path, img.width, img.height);
  return img;
}

Image16 Dataset::load_depth_raw(const Frame& frame) const {
  if (frame.depth_path.empty()) {
    throw FileError(frame.scene_dir, "no depth/ image for image " + std::to_string(frame.im_id));
  }
  Image16 raw = read_png16(frame.depth_path);
  check_size(frame.depth_path, raw.width, raw.height);
  return raw;
}

Dataset::Depth Dataset::load_depth(const Frame& frame) const {
  const Image16 raw = load_depth_raw(frame);
  Depth d;
  d.width = raw.width;
  d.height = raw.height;
  d.metres.resize(raw.data.size());
  const double scale = frame.camera.depth_scale / 1000.0;  // raw -> mm -> m
  for (size_t i = 0; i < raw.data.size(); ++i)
    d.metres[i] = static_cast<float>(raw.data[i] * scale);
  return d;
}

Image8 Dataset::load_mask_visib(const Frame& frame, size_t gt_index) const {
  const std::string path = frame.mask_visib_path(gt_index);
  Image8 img = read_image8(path, 1);
  check_size(path, img.width, img.height);
  return img;
}

}  // namespace pvn3d::bop
