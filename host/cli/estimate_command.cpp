// pvn3d estimate: the poses of the objects in one RGB-D frame (PoseEstimator), printed, written
// as JSON, and optionally drawn over the image.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "host/cli/args.h"
#include "host/cli/commands.h"
#include "host/cli/icp_models.h"
#include "host/cli/overlay.h"
#include "host/io/camera_json.h"
#include "host/io/image_io.h"
#include "host/io/json_fields.h"
#include "host/mesh/mesh.h"
#include "pvn3d/pose_estimator.h"

namespace pvn3d::cli {

const char* const kEstimateUsage =
    "  estimate --model M --rgb R.png --depth D.png --camera cam.json [options]\n"
    "      the 6DoF poses of the model's objects in one frame (depth: 16-bit PNG)\n"
    "      --depth-scale S (raw depth units per metre; default: 1000 / the camera file's BOP\n"
    "        depth_scale)  --out poses.json  --overlay out.png (boxes and axes over the image)\n"
    "      --multi-instance  --min-votes N (30)  --points N  --seed S  --device D\n"
    "      --icp-models DIR (BOP models: obj_NNNNNN.ply in mm, one per class; enables ICP)\n"
    "      --mean-shift auto|official|densest (auto: densest on CPU devices)\n";

namespace {

MeanShiftMode parse_mean_shift(const std::string& s) {
  if (s == "auto") return MeanShiftMode::kAuto;
  if (s == "official") return MeanShiftMode::kOfficial;
  if (s == "densest") return MeanShiftMode::kDensest;
  throw std::runtime_error("estimate: --mean-shift must be auto, official or densest");
}

nlohmann::json pose_json(const ObjectPose& o) {
  return {{"class_id", o.class_id},   {"class_name", o.class_name}, {"instance", o.instance},
          {"R", o.rotation},          {"t", o.translation},         {"score", o.score},
          {"inliers", o.inliers},     {"points", o.points},         {"center", o.center},
          {"keypoints", o.keypoints}, {"fit_rmse", o.fit_rmse}};
}

}  // namespace

int estimate_command(int argc, char** argv) {
  const Args a("estimate", argc, argv,
               {{"--model", true},
                {"--rgb", true},
                {"--depth", true},
                {"--camera", true},
                {"--depth-scale", true},
                {"--out", true},
                {"--overlay", true},
                {"--multi-instance", false},
                {"--min-votes", true},
                {"--points", true},
                {"--seed", true},
                {"--device", true},
                {"--icp-models", true},
                {"--mean-shift", true}});
  for (const char* required : {"--model", "--rgb", "--depth", "--camera"})
    if (!a.has(required))
      throw std::runtime_error(std::string("estimate: ") + required + " is required");
  if (!a.positional().empty())
    throw std::runtime_error("estimate: unexpected argument '" + a.positional()[0] + "'");

  const Image8 rgb = read_image8(*a.get("--rgb"), 3);
  const Image16 depth = read_png16(*a.get("--depth"));
  const CameraFile camera = read_camera_json(*a.get("--camera"));
  float units_per_metre = 0;
  if (a.has("--depth-scale")) {
    units_per_metre = static_cast<float>(a.number("--depth-scale", 0));
    if (!(units_per_metre > 0))
      throw std::runtime_error("estimate: --depth-scale must be positive");
  } else if (camera.units_per_metre) {
    units_per_metre = *camera.units_per_metre;
  } else {
    throw std::runtime_error(
        "estimate: the camera file has no depth_scale; pass --depth-scale "
        "(raw depth units per metre, e.g. 1000 for millimetres)");
  }
  if (camera.width && (*camera.width != rgb.width || *camera.height != rgb.height))
    throw std::runtime_error("estimate: the camera file is for " + std::to_string(*camera.width) +
                             " x " + std::to_string(*camera.height) + " images, the RGB image is " +
                             std::to_string(rgb.width) + " x " + std::to_string(rgb.height));

  EstimatorOptions options;
  options.device = a.get("--device", "");
  options.multi_instance = a.has("--multi-instance");
  options.min_instance_votes = static_cast<int>(a.integer("--min-votes", 30, 1, 1 << 20));
  options.num_points = static_cast<int>(a.integer("--points", 0, 0, 1 << 20));
  options.sample_seed = static_cast<uint32_t>(a.integer("--seed", 0, 0, UINT32_MAX));
  options.mean_shift = parse_mean_shift(a.get("--mean-shift", "auto"));
  if (const auto dir = a.get("--icp-models")) {
    options.icp = true;
    options.icp_model_points = load_icp_models(*dir);
  }
  PoseEstimator estimator(*a.get("--model"), options);

  const CameraIntrinsics k{camera.fx, camera.fy, camera.cx, camera.cy};
  const RgbImage rgb_view{rgb.width, rgb.height, rgb.data};
  const DepthImage depth_view{depth.width, depth.height, depth.data};
  const FrameResult r = estimator.estimate(rgb_view, depth_view, k, units_per_metre);

  std::cout << "device   " << estimator.device_name() << "\n"
            << "model    " << *a.get("--model") << " (" << estimator.model().config << ", "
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

  if (const auto out = a.get("--out")) {
    nlohmann::json objects = nlohmann::json::array();
    for (const ObjectPose& o : r.objects)
      objects.push_back(pose_json(o));
    write_json_file(*out, {{"model", *a.get("--model")},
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
    std::cout << "wrote    " << *out << "\n";
  }
  if (const auto overlay = a.get("--overlay")) {
    write_overlay(*overlay, rgb_view, k, r.objects, estimator.model().objects);
    std::cout << "wrote    " << *overlay << "\n";
  }
  return r.usable ? 0 : 3;
}

}  // namespace pvn3d::cli
