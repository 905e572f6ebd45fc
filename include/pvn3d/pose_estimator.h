// pvn3d-vk's public API: 6DoF poses of known objects from one RGB-D frame.
//
//   pvn3d::PoseEstimator estimator("ycb.pvn3d");
//   pvn3d::FrameResult r = estimator.estimate(rgb, depth, {fx, fy, cx, cy}, 10000.0f);
//   for (const pvn3d::ObjectPose& o : r.objects) use(o.class_name, o.rotation, o.translation);
//
// The estimator builds everything once, at construction: preprocessing (depth to metres, optional
// hole filling, back-projection, kNN-50 normals, sampling N points), the PVN3D network and the
// voting (mean-shift of centre and keypoint votes) as one recorded Vulkan command buffer, then the
// least-squares pose fit on the host. estimate() uploads the frame, replays that command buffer,
// reads back a few keypoints per object and fits: no allocation of device memory, no pipeline
// creation, no recording per frame.
//
// Threads: an estimator is not thread-safe; use one per thread (several may share one device:
// see the constructor taking a device).
//
// Errors: the constructor throws pvn3d::Error (a std::runtime_error) when the model file is
// missing or malformed (ModelError, naming the tensor or field), when no Vulkan device is usable
// (the message names the packages to install), or when the device lacks memory for the model;
// std::invalid_argument for inconsistent options. estimate() throws std::invalid_argument for
// images of the wrong size or non-positive intrinsics or depth scale, and pvn3d::Error for device
// failures (device lost). A frame with too few valid depth pixels is not an error: the result
// says so (usable = false, reason).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace pvn3d {

class Context;

// Pinhole intrinsics in pixels, OpenCV's convention: u = fx * x / z + cx, v = fy * y / z + cy in
// the camera frame (x right, y down, z forward). Poses come back in that frame, in metres.
struct CameraIntrinsics {
  float fx = 0, fy = 0, cx = 0, cy = 0;
};

struct RgbImage {
  int width = 0, height = 0;
  std::span<const uint8_t> pixels;  // height x width x 3, row-major, R G B
};

struct DepthImage {
  int width = 0, height = 0;
  std::span<const uint16_t> pixels;  // height x width; 0 = no measurement
};

enum class MeanShiftMode {
  kAuto,      // kDensest on CPU Vulkan devices (lavapipe), kOfficial on GPUs
  kOfficial,  // PVN3D's rule: every vote moves until the largest shift is below 1e-3 bandwidth
  kDensest,   // only the seed that becomes the mode moves: modes within micrometres, far cheaper
};

// The confidence below which a pose is not reported by default (EstimatorOptions::min_confidence),
// chosen on synthetic frames (bench/RESULTS.md, "Poses an app can trust").
inline constexpr double kDefaultMinConfidence = 0.2;

struct EstimatorOptions {
  // Device index or name substring; empty: $PVN3D_DEVICE, else discrete > integrated > CPU.
  std::string device;
  // Points sampled per frame; 0: the model's own (12288 for official models).
  int num_points = 0;
  // Beyond the official code (one instance per class): every centre cluster with at least
  // min_instance_votes votes becomes its own instance, up to max_instances_per_class; 0 scales
  // the threshold with the points sampled (3 per 1024, host/estimator/instance_votes.h) and
  // leaves the rest to the confidence, which weighs each instance's points against what its
  // visible size should give.
  bool multi_instance = false;
  int min_instance_votes = 0;
  int max_instances_per_class = 4;
  MeanShiftMode mean_shift = MeanShiftMode::kAuto;
  // Point-to-point ICP of each pose against the object's model points (object frame, metres),
  // icp_model_points[class_id]; classes left empty are not refined.
  bool icp = false;
  int icp_iterations = 8;
  std::vector<std::vector<std::array<float, 3>>> icp_model_points;
  // Poses whose confidence (ObjectPose::confidence) is below this are not reported; 0 keeps all.
  double min_confidence = kDefaultMinConfidence;
  // Seeds the uniform random choice of sampled pixels.
  uint32_t sample_seed = 0;
  // GPU timestamps around every node (see node_times()); costs a little per frame.
  bool profile = false;
  // Turn on VK_LAYER_KHRONOS_validation (also $PVN3D_VALIDATION=1).
  bool validation = false;
};

struct ObjectPose {
  int class_id = 0;  // 1.. (0 is the background)
  std::string class_name;
  int instance = 0;                                 // 0.. within its class
  std::array<std::array<double, 3>, 3> rotation{};  // object -> camera, row-major
  std::array<double, 3> translation{};              // metres
  // The fraction of the object's points whose centre votes agree with the voted centre
  // (inliers / points), in [0, 1].
  double score = 0;
  int inliers = 0;
  int points = 0;
  std::array<double, 3> center{};                // voted centre, camera frame
  std::vector<std::array<double, 3>> keypoints;  // voted keypoints, camera frame
  double fit_rmse = 0;                           // RMS residual of the keypoint fit, metres
  // How likely the pose is right (ADD-S < 2 cm), in [0, 1], from the evidence below
  // (host/estimator/pose_confidence.h says how).
  double confidence = 0;
  struct Evidence {
    // name -> value, the confidence model's inputs: votes, surface (visible-surface agreement
    // with the observed depth), visible_share, points_explained (share of the instance's points
    // near the posed model), log_support (log of points / expected points), its square,
    // fit_relative (fit_rmse / diameter), log_points.
    std::vector<std::pair<std::string, double>> features;
    double expected_points = 0;  // the points its unoccluded visible surface should receive
    // Camera-facing surface samples on valid depth: near the observed depth, in front of it,
    // behind it; the instance's points near the posed surface, of those checked.
    int surface_agreeing = 0, surface_contradicted = 0, surface_occluded = 0;
    int points_explained = 0, points_checked = 0;
    bool surface_checked = false;  // false: the model file has no surface samples
    double feature(const std::string& name) const {
      for (const auto& [n, v] : features)
        if (n == name) return v;
      return 0;
    }
  } evidence;
};

struct StageTimes {
  double upload_ms = 0;   // frame into host-visible memory
  double device_ms = 0;   // submit to completion: preprocessing, network, voting
  double fitting_ms = 0;  // read-back of the voted keypoints and the least-squares fits
  double icp_ms = 0;      // ICP (device and host), when enabled
  double total_ms = 0;    // all of estimate()
  // From GPU timestamps, when EstimatorOptions::profile is on (else 0):
  double preprocess_ms = 0, network_ms = 0, voting_ms = 0;
};

struct FrameResult {
  bool usable = false;  // enough valid depth pixels to estimate anything
  std::string reason;   // why not, when not
  int valid_points = 0;
  std::vector<ObjectPose> objects;
  int low_confidence = 0;  // poses found but not reported (below EstimatorOptions::min_confidence)
  StageTimes times;
};

struct NodeTime {
  std::string name, type;
  double ms = 0;
  double flops = 0;  // 0 when the op has no meaningful count
};

struct ObjectSummary {
  std::string name;
  std::vector<std::array<float, 3>> keypoints;    // object frame, metres
  std::array<std::array<float, 3>, 8> corners{};  // axis-aligned bounding box
  std::array<float, 3> center{};
  float radius = 0, diameter = 0;
  bool symmetric = false;
};

struct ModelSummary {
  std::string config;  // "full", "tiny", ...
  int width = 0, height = 0, num_points = 0;
  std::vector<std::string> classes;    // [0] = background
  std::vector<ObjectSummary> objects;  // for classes 1.., in order
  int64_t parameters = 0;
  std::string source;  // where the weights came from
};

struct MemorySummary {
  size_t activation_bytes = 0;        // planned, after reuse
  size_t activation_naive_bytes = 0;  // without reuse
  size_t constant_bytes = 0;
  size_t staging_bytes = 0;
};

// A Vulkan device several estimators share (for example one per thread). `memory_limit_bytes`
// caps the device memory the estimators on it may use (0: the device's own size); a model that
// does not fit is refused when its estimator is made, never later.
std::shared_ptr<Context> open_device(const std::string& device = "", bool validation = false,
                                     uint64_t memory_limit_bytes = 0);

class PoseEstimator {
 public:
  explicit PoseEstimator(const std::string& model_path, const EstimatorOptions& options = {});
  PoseEstimator(const std::string& model_path, const EstimatorOptions& options,
                std::shared_ptr<Context> device);
  ~PoseEstimator();
  PoseEstimator(PoseEstimator&&) noexcept;
  PoseEstimator& operator=(PoseEstimator&&) noexcept;

  // `depth_scale`: raw depth units per metre (YCB-Video 10000, LineMOD 1000, a BOP dataset
  // 1000 / its depth_scale).
  FrameResult estimate(const RgbImage& rgb, const DepthImage& depth, const CameraIntrinsics& k,
                       float depth_scale);

  const ModelSummary& model() const;
  std::string device_name() const;
  MemorySummary memory() const;
  // Per-node GPU times of the last frame (profile = true), in graph order.
  std::vector<NodeTime> node_times() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pvn3d
