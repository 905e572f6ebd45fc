// pvn3d estimate: the poses of the objects in one RGB-D frame (PoseEstimator), printed, written
// as JSON, and optionally drawn over the image.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <tuple>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/icp_models.h"
#include "host/cli/output_paths.h"
#include "host/cli/overlay.h"
#include "host/cli/precision_option.h"
#include "host/io/camera_json.h"
#include "host/io/file_error.h"
#include "host/io/files.h"
#include "host/io/image_header.h"
#include "host/io/image_io.h"
#include "host/mesh/mesh.h"
#include "host/network_config.h"
#include "pvn3d/pose_estimator.h"
#include "runtime/context.h"
#include "runtime/device_info.h"

namespace pvn3d::cli {

namespace {

MeanShiftMode parse_mean_shift(const std::string& s) {
  if (s == "official") return MeanShiftMode::kOfficial;
  if (s == "densest") return MeanShiftMode::kDensest;
  return MeanShiftMode::kAuto;
}

nlohmann::json pose_json(const ObjectPose& o) {
  nlohmann::json features = nlohmann::json::object();
  for (const auto& [name, value] : o.evidence.features)
    features[name] = value;
  return {{"class_id", o.class_id},
          {"class_name", o.class_name},
          {"instance", o.instance},
          {"R", o.rotation},
          {"t", o.translation},
          {"score", o.score},
          {"inliers", o.inliers},
          {"points", o.points},
          {"center", o.center},
          {"keypoints", o.keypoints},
          {"fit_rmse", o.fit_rmse},
          {"confidence", o.confidence},
          {"evidence",
           {{"features", features},
            {"expected_points", o.evidence.expected_points},
            {"surface_agreeing", o.evidence.surface_agreeing},
            {"surface_contradicted", o.evidence.surface_contradicted},
            {"surface_occluded", o.evidence.surface_occluded},
            {"points_explained", o.evidence.points_explained},
            {"points_checked", o.evidence.points_checked},
            {"surface_checked", o.evidence.surface_checked}}}};
}

struct EstimateArgs {
  std::string model, rgb, depth, camera, out, overlay, device, icp_models;
  double depth_scale = 0, min_confidence = kDefaultMinConfidence;
  bool multi_instance = false, keep_all = false;
  long long min_votes = 0, points = 0, seed = 0;
  std::string mean_shift = "auto", precision = "auto";
};

int estimate_command(int argc, char** argv) {
  CLI::App app{kEstimateCommand.summary, "pvn3d estimate"};
  configure_app(app, exit_status_footer(",\n             3 the frame holds too little to "
                                        "estimate (the reason is printed, --out written)"));
  EstimateArgs e;
  app.add_option("--model", e.model, "the model file (.pvn3d)")->type_name("M")->required();
  app.add_option("--rgb", e.rgb,
                 "the colour image (PNG or JPEG, 8-bit RGB, any size: cropped to the model's "
                 "aspect ratio and resized to its size)")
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
  app.add_option("--min-votes", e.min_votes,
                 "votes a cluster needs with --multi-instance (0: 3 per 1024 points sampled)")
      ->type_name("N")
      ->transform(integer_in(0, 1 << 20));
  app.add_option("--min-confidence", e.min_confidence,
                 "report only poses with at least this confidence (0.2)")
      ->type_name("F")
      ->check(number_in(0, 1));
  app.add_flag("--keep-all", e.keep_all,
               "report every pose found, whatever its confidence (--min-confidence 0)");
  app.add_option("--points", e.points,
                 "points sampled per frame (0: the model's; at most " +
                     std::to_string(NetworkLimits::kMaxPoints) + ", " +
                     std::to_string(NetworkLimits::kMaxPointsSampledNormals) +
                     " with normals on the sampled points)")
      ->type_name("N")
      ->transform(integer_in(0, NetworkLimits::kMaxPoints));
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
  add_precision_option(app, e.precision);
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  const std::string model_path = e.model;

  // Everything that can be checked before the work is checked first, cheapest first: the
  // outputs, the inputs' headers and the camera, the device; then the model, which the images'
  // sizes are compared with before they are decoded.
  std::vector<NamedPath> outputs;
  if (*out) outputs.push_back({"--out", e.out});
  if (*overlay) {
    check_overlay_path(e.overlay);
    outputs.push_back({"--overlay", e.overlay});
  }
  check_outputs(
      outputs,
      {{"--model", e.model}, {"--rgb", e.rgb}, {"--depth", e.depth}, {"--camera", e.camera}});

  const std::vector<uint8_t> rgb_bytes = read_regular_file(e.rgb);
  const ImageHeader rgb_header = decode_image_header(rgb_bytes, e.rgb);
  for (const std::string& note : check_colour_input(rgb_header, e.rgb))
    std::cerr << "pvn3d estimate: warning: " << note << "\n";
  const std::vector<uint8_t> depth_bytes = read_regular_file(e.depth);
  const ImageHeader depth_header = decode_image_header(depth_bytes, e.depth);
  if (depth_header.format != ImageFormat::kPng || depth_header.bit_depth != 16 ||
      depth_header.channels != 1 || depth_header.palette)
    throw FileError(e.depth,
                    "expected a 16-bit single-channel PNG, got a " + depth_header.describe());
  if (depth_header.width != rgb_header.width || depth_header.height != rgb_header.height)
    throw FileError(e.depth, "the depth image is " + std::to_string(depth_header.width) + " x " +
                                 std::to_string(depth_header.height) + ", the RGB image " +
                                 std::to_string(rgb_header.width) + " x " +
                                 std::to_string(rgb_header.height));

  const CameraFile camera = read_camera_json(e.camera);
  float units_per_metre = 0;
  if (*depth_scale) {
    units_per_metre = static_cast<float>(e.depth_scale);
    if (!(e.depth_scale >= kMinUnitsPerMetre && e.depth_scale <= kMaxUnitsPerMetre))
      throw UsageError("--depth-scale", "expected " + std::to_string(int(kMinUnitsPerMetre)) +
                                            " to " + std::to_string(int(kMaxUnitsPerMetre)) +
                                            " raw depth units per metre (millimetres: 1000), got " +
                                            std::to_string(e.depth_scale));
  } else if (camera.units_per_metre) {
    units_per_metre = *camera.units_per_metre;
  } else {
    throw UsageError("--depth-scale", e.camera +
                                          " has no depth_scale: pass --depth-scale (raw depth "
                                          "units per metre, e.g. 1000 for millimetres)");
  }
  if (camera.width && (*camera.width != rgb_header.width || *camera.height != rgb_header.height))
    throw FileError(e.camera, "the camera file is for " + std::to_string(*camera.width) + " x " +
                                  std::to_string(*camera.height) + " images, the RGB image is " +
                                  std::to_string(rgb_header.width) + " x " +
                                  std::to_string(rgb_header.height));
  const std::string implausible =
      implausible_camera(camera.fx, camera.fy, camera.cx, camera.cy, units_per_metre,
                         rgb_header.width, rgb_header.height);
  if (!implausible.empty()) throw FileError(e.camera, implausible);
  // The device selector, before the model is loaded and its graph built.
  if (!e.device.empty()) select_device(list_devices(), e.device, "--device");

  EstimatorOptions options;
  options.device = e.device;
  options.multi_instance = e.multi_instance;
  options.min_instance_votes = static_cast<int>(e.min_votes);
  options.min_confidence = e.keep_all ? 0.0 : e.min_confidence;
  options.num_points = static_cast<int>(e.points);
  options.sample_seed = static_cast<uint32_t>(e.seed);
  options.mean_shift = parse_mean_shift(e.mean_shift);
  options.precision = parse_precision_option(e.precision);
  if (*icp_models) {
    options.icp = true;
    options.icp_model_points = load_icp_models(e.icp_models, "--icp-models");
  }
  PoseEstimator estimator(model_path, options);
  const ModelSummary& model = estimator.model();
  if (*icp_models && options.icp_model_points.size() < model.classes.size())
    std::cerr << "pvn3d estimate: warning: " << e.icp_models << " holds models for classes 1 to "
              << options.icp_model_points.size() - 1 << " of the model's "
              << model.classes.size() - 1 << "; the others are not refined\n";
  // Compared before decoding: a small file can inflate to gigabytes.
  for (const auto& [option, path, h] :
       {std::tuple{"--rgb", e.rgb, rgb_header}, std::tuple{"--depth", e.depth, depth_header}})
    if (static_cast<int64_t>(h.width) * h.height > options.max_frame_pixels)
      throw FileError(path,
                      "the image is " + std::to_string(h.width) + " x " + std::to_string(h.height) +
                          " = " + std::to_string(static_cast<int64_t>(h.width) * h.height) +
                          " pixels, more than the " + std::to_string(options.max_frame_pixels) +
                          " an estimator takes (" + option + ")");
  const Image8 rgb = decode_image8(rgb_bytes, 3, e.rgb);
  const Image16 depth = decode_png16(depth_bytes, e.depth);

  const CameraIntrinsics k{camera.fx, camera.fy, camera.cx, camera.cy};
  const ColorImage rgb_view{rgb.width, rgb.height, rgb.data};
  const DepthImage depth_view{depth.width, depth.height, depth.data};
  const FrameResult r = estimator.estimate(rgb_view, depth_view, k, units_per_metre);

  std::cout << "device   " << estimator.device_name() << "\n"
            << "model    " << model_path << " (" << model.config << ", " << model.classes.size() - 1
            << " objects)\n"
            << "frame    " << r.valid_points << " valid depth points"
            << (r.usable ? "" : ": not usable, " + r.reason) << "\n";
  for (const ObjectPose& o : r.objects) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "  %-20s #%d  t = (%.4f, %.4f, %.4f) m  confidence %.2f  fit_rmse %.1f mm  "
                  "(surface %.2f, points explained %.2f, %d points of %.0f expected)",
                  o.class_name.c_str(), o.instance, o.translation[0], o.translation[1],
                  o.translation[2], o.confidence, o.fit_rmse * 1000, o.evidence.feature("surface"),
                  o.evidence.feature("points_explained"), o.points, o.evidence.expected_points);
    std::cout << line << "\n";
  }
  if (r.low_confidence > 0)
    std::cout << "  (" << r.low_confidence << " more below confidence " << options.min_confidence
              << "; --keep-all shows them)\n";
  std::printf("time     %.1f ms (upload %.1f, device %.1f, fit %.1f, icp %.1f)\n", r.times.total_ms,
              r.times.upload_ms, r.times.device_ms, r.times.fitting_ms, r.times.icp_ms);

  // Every output is made in memory before the first is written.
  std::string poses_text;
  if (*out) {
    nlohmann::json objects = nlohmann::json::array();
    for (const ObjectPose& o : r.objects)
      objects.push_back(pose_json(o));
    poses_text = nlohmann::json{{"model", model_path},
                                {"device", estimator.device_name()},
                                {"usable", r.usable},
                                {"reason", r.reason},
                                {"valid_points", r.valid_points},
                                {"objects", objects},
                                {"low_confidence", r.low_confidence},
                                {"min_confidence", options.min_confidence},
                                {"times_ms",
                                 {{"total", r.times.total_ms},
                                  {"upload", r.times.upload_ms},
                                  {"device", r.times.device_ms},
                                  {"fit", r.times.fitting_ms},
                                  {"icp", r.times.icp_ms}}}}
                     .dump(2) +
                 "\n";
  }
  std::vector<uint8_t> overlay_bytes;
  if (*overlay) overlay_bytes = encode_overlay(e.overlay, rgb_view, k, r.objects, model.objects);
  if (*out) {
    write_file_atomically(e.out, poses_text);
    std::cout << "wrote    " << e.out << "\n";
  }
  if (*overlay) {
    write_file_atomically(e.overlay, overlay_bytes);
    std::cout << "wrote    " << e.overlay << "\n";
  }
  return r.usable ? kExitOk : kExitUnusable;
}

}  // namespace

const Command kEstimateCommand{
    "estimate", "the 6DoF poses of the model's objects in one RGB-D frame", estimate_command};

}  // namespace pvn3d::cli
