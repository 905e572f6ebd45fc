#include "host/synth/bop_writer.h"

#include <filesystem>

#include "host/eval/bop_dataset.h"
#include "host/io/json_fields.h"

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

void write_models(const std::string& models_dir, const std::vector<SynthObject>& objects) {
  fs::create_directories(models_dir);
  nlohmann::json info = nlohmann::json::object();
  for (size_t i = 0; i < objects.size(); ++i) {
    const int obj_id = static_cast<int>(i) + 1;
    Mesh mm = objects[i].mesh;
    for (auto& p : mm.positions)
      p *= 1000.f;  // metres -> BOP millimetres
    write_ply((fs::path(models_dir) / ("obj_" + bop::bop_id(obj_id) + ".ply")).string(), mm,
              {"pvn3d synth object '" + objects[i].name + "', millimetres",
               "source " + objects[i].source});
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
    info[std::to_string(obj_id)] = o;
  }
  write_json_file((fs::path(models_dir) / "models_info.json").string(), info);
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
