// A reader for datasets in the BOP format (docs/bop-notes.md; the BOP toolkit's
// docs/bop_datasets_format.md):
//
//   DIR/models[_eval]/models_info.json, obj_000001.ply ...
//   DIR/camera.json                      (optional: width, height, ...)
//   DIR/SPLIT/SCENE(6 digits)/scene_camera.json        required per scene
//                            scene_gt.json, scene_gt_info.json   optional (hidden test sets)
//                            rgb/ (or gray/), depth/, mask_visib/ IMAGE.png|jpg   optional
//
// Units are BOP's: millimetres for translations, model points and diameters; raw depth times
// `depth_scale` gives millimetres. PVN3D works in metres: convert at the edge (load_depth gives
// metres; the evaluator divides poses and model points by 1000) and say so in names (`_mm`).
//
// Missing optional files are tolerated; a malformed file is refused with an error naming the
// file and the field ("scene_gt.json: image 3, instance 0: 'cam_R_m2c': expected 9 numbers").
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "host/io/image_io.h"

namespace pvn3d::bop {

struct ContinuousSymmetry {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();
};

struct ObjectInfo {
  int obj_id = 0;
  double diameter_mm = 0;
  bool has_extent = false;  // min_* and size_* present
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero(), size_mm = Eigen::Vector3d::Zero();
  std::vector<Eigen::Matrix4d> symmetries_discrete;  // translation in mm
  std::vector<ContinuousSymmetry> symmetries_continuous;
  bool has_symmetry() const {
    return !symmetries_discrete.empty() || !symmetries_continuous.empty();
  }
};

// models_info.json: diameter required (> 0); min/size optional but all six or none;
// symmetries optional.
std::map<int, ObjectInfo> read_models_info(const std::string& path);

struct Camera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  double depth_scale = 1.0;  // raw depth x depth_scale = millimetres
  bool has_world = false;    // cam_R_w2c / cam_t_w2c present
  Eigen::Matrix3d R_w2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_w2c_mm = Eigen::Vector3d::Zero();
};

struct GtInstance {
  int obj_id = 0;
  Eigen::Matrix3d R_m2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m2c_mm = Eigen::Vector3d::Zero();
};

struct GtInfo {
  std::array<int, 4> bbox_obj{}, bbox_visib{};  // x, y, w, h
  long long px_count_all = 0, px_count_valid = 0, px_count_visib = 0;
  double visib_fract = 0;
};

struct Frame {
  int scene_id = 0, im_id = 0;
  std::string scene_dir;
  Camera camera;
  std::vector<GtInstance> gt;        // empty when the scene has no scene_gt.json
  std::vector<GtInfo> gt_info;       // one per gt instance, or empty without scene_gt_info.json
  std::string rgb_path, depth_path;  // empty when the file is not there
  // DIR/mask_visib/IMAGE_GT.png (whether or not it exists).
  std::string mask_visib_path(size_t gt_index) const;
};

struct Scene {
  int scene_id = 0;
  std::string dir;
  bool has_gt = false, has_gt_info = false;
  std::vector<Frame> frames;  // ascending image id
};

Scene read_scene(const std::string& scene_dir, int scene_id);

class Dataset {
 public:
  // `models` names the model folder under `root` ("models", "models_eval", ...); empty picks
  // models_eval when it exists (BOP's resampled models for error computation), else models.
  // A missing model folder or models_info.json leaves objects() empty.
  static Dataset open(const std::string& root, const std::string& split,
                      const std::string& models = "");

  const std::string& root() const { return root_; }
  const std::string& split() const { return split_; }
  const std::string& models_dir() const { return models_dir_; }  // empty when none
  const std::map<int, ObjectInfo>& objects() const { return objects_; }
  const std::vector<Scene>& scenes() const { return scenes_; }
  size_t frame_count() const;
  // Object names from DIR/dataset_info.json ("objects": [{"obj_id", "name"}], as pvn3d synth
  // writes it) when present; BOP itself has no names.
  const std::map<int, std::string>& object_names() const { return names_; }
  // MODELS_DIR/obj_000012.ply
  std::string model_path(int obj_id) const;
  // From DIR/camera.json when present, checked against every image loaded; 0 when unknown.
  int width() const { return width_; }
  int height() const { return height_; }

  Image8 load_rgb(const Frame& frame) const;  // 3 channels (grey images are expanded)
  // Depth in metres (raw x depth_scale / 1000); 0 where the sensor gave nothing.
  struct Depth {
    int width = 0, height = 0;
    std::vector<float> metres;
  };
  Depth load_depth(const Frame& frame) const;
  // The 16-bit values as stored (x frame.camera.depth_scale = mm).
  Image16 load_depth_raw(const Frame& frame) const;
  Image8 load_mask_visib(const Frame& frame, size_t gt_index) const;  // 1 channel, 0 or 255

 private:
  void check_size(const std::string& path, int w, int h) const;

  std::string root_, split_, models_dir_;
  std::map<int, ObjectInfo> objects_;
  std::map<int, std::string> names_;
  std::vector<Scene> scenes_;
  int width_ = 0, height_ = 0;
};

// "000012": BOP's 6-digit ids in file names.
std::string bop_id(int id);

}  // namespace pvn3d::bop
