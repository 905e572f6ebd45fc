// pvn3d estimate: the poses of the objects in one RGB-D frame (PoseEstimator), printed, written
// as JSON, and optionally drawn over the image.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/icp_models.h"
#include "host/cli/overlay.h"
#include "host/io/camera_json.h"
#include "host/io/image_io.h"
#include "host/io/json_fields.h"
#include "host/mesh/mesh.h"
#include "pvn3d/pose_estimator.h"

namespace pvn3d::cli {

namespace {

MeanShiftMode parse_mean_shift(const std::string& s) {
  if (s == "official") return MeanShiftMode::kOfficial;
  if (s == "densest") return MeanShiftMode::kDensest;
  return MeanShiftMode::kAuto;
}

nlohmann::json pose_json(const ObjectPose& o) {
  return {{"class_id", o.class_id},   {"class_name", o.class_name}, {"instance", o.instance},
          {"R", o.rotation},          {"t", o.translation},         {"score", o.score},
          {"inliers", o.inliers},     {"points", o.points},         {"center", o.center},
          {"keypoints", o.keypoints}, {"fit_rmse", o.fit_rmse}};
}

struct EstimateArgs {
  std::string model, rgb, depth, camera, out, overlay, device, icp_models;
  double depth_scale = 0;
  bool multi_instance = false;
  long long min_votes = 30, points = 0, seed = 0;
  std::string mean_shift = "auto";
};

int estimate_command(int argc, char** argv) {
  CLI::App app{kEstimateCommand.summary, "pvn3d estimate"};
  configure_app(app, exit_status_footer(",\n             3 the frame holds too little to "
                                        "estimate (the reason is printed, --out written)"));
  EstimateArgs e;
  app.add_option("--model", e.model, "the model file (.pvn3d)")->type_name("M")->required();
  app.add_option("--rgb", e.rgb, "the colour image (PNG or JPEG, 8-bit RGB, the model's size)")
      ->type_name("R.png")
      ->required();
  app.add_option("--depth", e.depth, "the depth image (16-bit single-channel PNG)")
      ->type_name("D.png")
      ->required();
  app.add_option("--camera", e.camera,
                 "BOP camera file: fx, fy, cx, cy (or cam_K), optional depth_scale, width, height")
      ->type_name("cam.json")
      ->required();
  const CLI::Option* depth_scale =
      app.add_option("--depth-scale", e.depth_scale,
                     "raw depth units per metre (default: 1000 / the camera file's BOP "
                     "depth_scale)")
          ->type_name("S")
          ->check(positive_number());
  const CLI::Option* out =
      app.add_option("--out", e.out, "write the poses as JSON")->type_name("poses.json");
  const CLI::Option* overlay =
      app.add_option("--overlay", e.overlay, "draw each object's box and axes over the image")
          ->type_name("out.png");
  app.add_flag("--multi-instance", e.multi_instance,
               "every centre cluster with enough votes is an instance (official: one per class)");
  app.add_option("--min-votes", e.min_votes, "votes a cluster needs with --multi-instance (30)")
      ->type_name("N")
      ->transform(integer_in(1, 1 << 20));
  app.add_option("--points", e.points, "points sampled per frame (0: the model's)")
      ->type_name("N")
      ->transform(integer_in(0, 1 << 20));
  app.add_option("--seed", e.seed, "seed of the random choice of sampled pixels (0)")
      ->type_name("S")
      ->transform(integer_in(0, UINT32_MAX));
  app.add_option("--device", e.device, "device index or name substring (default: PVN3D_DEVICE)")
      ->type_name("D");
  const CLI::Option* icp_models =
      app.add_option("--icp-models", e.icp_models,
                     "refine every pose by ICP against BOP models DIR/obj_NNNNNN.ply (mm), one "
                     "per class")
          ->type_name("DIR");
  app.add_option("--mean-shift", e.mean_shift, "auto (densest on CPU devices), official or densest")
      ->type_name("MODE")
      ->check(one_of({"auto", "official", "densest"}));
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  const std::string model_path = e.model;

  const Image8 rgb = read_image8(e.rgb, 3);
  const Image16 depth = read_png16(e.depth);
  const CameraFile camera = read_camera_json(e.camera);
  float units_per_metre = 0;
  if (*depth_scale) {
    units_per_metre = static_cast<float>(e.depth_scale);
  } else if (camera.units_per_metre) {
    units_per_metre = *camera.units_per_metre;
  } else {
    throw UsageError("--depth-scale", e.camera +
                                          " has no depth_scale: pass --depth-scale (raw depth "
                                          "units per metre, e.g. 1000 for millimetres)");
  }
  if (camera.width && (*camera.width != rgb.width || *camera.height != rgb.height))
    throw std::runtime_error(e.camera + ": the camera file is for " +
                             std::to_string(*camera.width) + " x " +
                             std::to_string(*camera.height) + " images, the RGB image is " +
                             std::to_string(rgb.width) + " x " + std::to_string(rgb.height));

  EstimatorOptions options;
  options.device = e.device;
  options.multi_instance = e.multi_instance;
  options.min_instance_votes = static_cast<int>(e.min_votes);
  options.num_points = static_cast<int>(e.points);
  options.sample_seed = static_cast<uint32_t>(e.seed);
  options.mean_shift = parse_mean_shift(e.mean_shift);
  if (*icp_models) {
    options.icp = true;
    options.icp_model_points = load_icp_models(e.icp_models);
  }
  PoseEstimator estimator(model_path, options);

  const CameraIntrinsics k{camera.fx, camera.fy, camera.cx, camera.cy};
  const RgbImage rgb_view{rgb.width, rgb.height, rgb.data};
  const DepthImage depth_view{depth.width, depth.height, depth.data};
  const FrameResult r = estimator.estimate(rgb_view, depth_view, k, units_per_metre);

  std::cout << "device   " << estimator.device_name() << "\n"
            << "model    " << model_path << " (" << estimator.model().config << ", "
            << estimator.model().classes.size() - 1 << " objects)\n"
            << "frame    " << r.valid_points << " valid depth points"
            << (r.usable ? "" : ": not usable, " + r.reason) << "\n";
  for (const ObjectPose& o : r.objects) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "  %-20s #%d  t = (%.4f, %.4f, %.4f) m  score %.2f (%d of %d points)",
                  o.class_name.c_str(), o.instance, o.translation[0], o.translation[1],
                  o.translation[2], o.score, o.inliers, o.points);
    std::cout << line << "\n";
  }
  std::printf("time     %.1f ms (upload %.1f, device %.1f, fit %.1f, icp %.1f)\n", r.times.total_ms,
              r.times.upload_ms, r.times.device_ms, r.times.fitting_ms, r.times.icp_ms);

  if (*out) {
    nlohmann::json objects = nlohmann::json::array();
    for (const ObjectPose& o : r.objects)
      objects.push_back(pose_json(o));
    write_json_file(e.out, {{"model", model_path},
                            {"device", estimator.device_name()},
                            {"usable", r.usable},
                            {"reason", r.reason},
                            {"valid_points", r.valid_points},
                            {"objects", objects},
                            {"times_ms",
                             {{"total", r.times.total_ms},
                              {"upload", r.times.upload_ms},
                              {"device", r.times.device_ms},
                              {"fit", r.times.fitting_ms},
                              {"icp", r.times.icp_ms}}}});
    std::cout << "wrote    " << e.out << "\n";
  }
  if (*overlay) {
    write_overlay(e.overlay, rgb_view, k, r.objects, estimator.model().objects);
    std::cout << "wrote    " << e.overlay << "\n";
  }
  return r.usable ? kExitOk : kExitUnusable;
}

}  // namespace

const Command kEstimateCommand{
    "estimate", "the 6DoF poses of the model's objects in one RGB-D frame", estimate_command};

}  // namespace pvn3d::cli
