#include "host/synth/bop_writer.h"

#include <cstdio>
#include <filesystem>

#include "host/eval/bop_dataset.h"
#include "host/io/json_fields.h"
#include "host/mesh/resample.h"

namespace fs = std::filesystem;

namespace pvn3d::synth {

namespace {

nlohmann::json mat3(const Eigen::Matrix3d& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      j.push_back(m(r, c));
  return j;
}

nlohmann::json vec3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

void write_models(const std::string& root, const std::vector<SynthObject>& objects) {
  const fs::path models = fs::path(root) / "models", eval = fs::path(root) / "models_eval";
  fs::create_directories(models);
  fs::create_directories(eval);
  nlohmann::json info = nlohmann::json::object();
  char spacing[32];
  std::snprintf(spacing, sizeof spacing, "%g mm", kEvalSpacingMm);
  for (size_t i = 0; i < objects.size(); ++i) {
    const int obj_id = static_cast<int>(i) + 1;
    const std::string file = "obj_" + bop::bop_id(obj_id) + ".ply";
    Mesh mm = objects[i].mesh;
    for (auto& p : mm.positions)
      p *= 1000.f;  // metres -> BOP millimetres
    write_ply((models / file).string(), mm,
              {"pvn3d synth object '" + objects[i].name + "', millimetres",
               "source " + objects[i].source});
    write_ply((eval / file).string(), resample_evenly(mm, static_cast<float>(kEvalSpacingMm)),
              {"pvn3d synth object '" + objects[i].name + "', millimetres",
               std::string("evenly resampled for evaluation, ") + spacing + " between vertices"});
    // The statistics describe models/, as the toolkit's calc_model_info.py does; models_eval
    // gets a copy (BOP's models_eval/models_info.json is the same file).
    const Bounds b = mesh_bounds(mm);
    nlohmann::json o = {{"diameter", mesh_diameter(mm)},
                        {"min_x", b.min.x()},
                        {"min_y", b.min.y()},
                        {"min_z", b.min.z()},
                        {"size_x", b.size().x()},
                        {"size_y", b.size().y()},
                        {"size_z", b.size().z()}};
    if (objects[i].symmetric_z) {
      o["symmetries_continuous"] = {{{"axis", {0, 0, 1}}, {"offset", {0, 0, 0}}}};
    }
    if (!objects[i].symmetries_discrete.empty()) {
      nlohmann::json list = nlohmann::json::array();
      for (const Eigen::Matrix4d& T : objects[i].symmetries_discrete) {
        nlohmann::json m = nlohmann::json::array();
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c)
            m.push_back(r < 3 && c == 3 ? T(r, c) * 1000.0 : T(r, c));  // translation in mm
        list.push_back(m);
      }
      o["symmetries_discrete"] = list;
    }
    info[std::to_string(obj_id)] = o;
  }
  write_json_file((models / "models_info.json").string(), info);
  write_json_file((eval / "models_info.json").string(), info);
}

void write_camera_json(const std::string& path, const PinholeCamera& c, double depth_scale) {
  write_json_file(path, {{"cx", c.cx},
                         {"cy", c.cy},
                         {"depth_scale", depth_scale},
                         {"fx", c.fx},
                         {"fy", c.fy},
                         {"height", c.height},
                         {"width", c.width}});
}

void write_frame_images(const std::string& scene_dir, int im_id, const RenderedFrame& f) {
  const fs::path d(scene_dir);
  const std::string im = bop::bop_id(im_id);
  write_png8((d / "rgb" / (im + ".png")).string(), f.rgb);
  write_png16((d / "depth" / (im + ".png")).string(), f.depth);
  for (size_t k = 0; k < f.mask_visib.size(); ++k) {
    const std::string name = im + "_" + bop::bop_id(static_cast<int>(k)) + ".png";
    write_mask_png((d / "mask_visib" / name).string(), f.mask_visib[k]);
    if (k < f.mask.size()) write_mask_png((d / "mask" / name).string(), f.mask[k]);
  }
}

nlohmann::json scene_camera_entry(const PinholeCamera& camera, const SceneSample& scene,
                                  double depth_scale) {
  return {{"cam_K", mat3(camera.K())},
          {"depth_scale", depth_scale},
          {"cam_R_w2c", mat3(scene.R_w2c)},
          {"cam_t_w2c", vec3(scene.t_w2c * 1000.0)}};
}

nlohmann::json scene_gt_entry(const RenderedFrame& f) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& g : f.gt) {
    list.push_back({{"cam_R_m2c", mat3(g.R_m2c)},
                    {"cam_t_m2c", vec3(g.t_m2c * 1000.0)},
                    {"obj_id", g.object + 1}});
  }
  return list;
}

nlohmann::json scene_gt_info_entry(const RenderedFrame& f) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& g : f.gt) {
    list.push_back({{"bbox_obj", g.bbox_obj},
                    {"bbox_visib", g.bbox_visib},
                    {"px_count_all", g.px_count_all},
                    {"px_count_valid", g.px_count_valid},
                    {"px_count_visib", g.px_count_visib},
                    {"visib_fract", g.visib_fract}});
  }
  return list;
}

}  // namespace pvn3d::synth
