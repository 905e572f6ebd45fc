// pvn3d-vk's public C++ API: 6DoF poses of known objects from RGB-D frames.
//
//   pvn3d::PoseEstimator estimator("ycb.pvn3d");
//   pvn3d::FrameResult r = estimator.estimate({w, h, rgb}, {w, h, depth}, {fx, fy, cx, cy}, 10000);
//   for (const pvn3d::ObjectPose& o : r.objects) use(o.class_name, o.rotation, o.translation);
//
// The estimator builds everything once, at construction: preprocessing (the frame brought to the
// model's size, depth to metres, optional hole filling, back-projection, kNN-50 normals, sampling
// N points), the PVN3D network and the voting (mean-shift of centre and keypoint votes) as one
// recorded Vulkan command buffer per frame in flight, then the least-squares pose fit on the host.
// A frame is an upload, one submission and a read-back of a few keypoints per object: no
// allocation of device memory, no pipeline creation, no recording per frame.
//
// Frames (ColorImage, DepthImage) come as apps have them: RGB8, BGR8, RGBA8 or BGRA8 colour with
// any row stride; u16 depth with a scale, or float depth; any size. The device crops the frame to
// the model's aspect ratio (centred) and resizes it to the model's size, bilinear for colour,
// nearest for depth (no depth is invented across an object's edge); the intrinsics are adjusted to
// match exactly (docs/inputs.md, "Frames of any size"), and poses come back in the camera's frame.
//
// Frames in flight: submit() uploads a frame and returns at once with a Ticket; wait(ticket)
// returns its result. With frames_in_flight = 2 (the default) the host uploads frame N + 1 and
// fits frame N while the device runs; estimate() is submit() + wait().
//
// Threads: an estimator is not thread-safe; use one per thread. Estimators sharing one Device
// (open_device) run concurrently: only the queue submission itself is serialised.
//
// Errors (include/pvn3d/error.h): the constructor throws ModelError for a missing or malformed
// model file (naming the tensor or field), VulkanError when no Vulkan device is usable (the message
// names the packages to install) or memory runs out, pvn3d::Error when the model does not fit the
// device's memory; std::invalid_argument for inconsistent options. submit() and estimate() throw
// std::invalid_argument for a frame or camera that breaks the rules below (the message names the
// value), wait() and poll() for a ticket that is not in flight. A device failure (device lost, a
// frame that takes longer than device_timeout_ms) throws VulkanError and leaves the estimator
// failed: every later call throws StateError quoting that first error. A moved-from estimator
// throws StateError. A frame with too few valid depth pixels is not an error: the result says so
// (usable = false, reason).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pvn3d/api.h"
#include "pvn3d/error.h"
#include "pvn3d/version.h"

namespace pvn3d {

// Pinhole intrinsics in pixels, OpenCV's convention: u = fx * x / z + cx, v = fy * y / z + cy in
// the camera frame (x right, y down, z forward), pixel (0, 0)'s centre at u = v = 0. Poses come
// back in that frame, in metres.
struct CameraIntrinsics {
  float fx = 0, fy = 0, cx = 0, cy = 0;
};

// Byte order of a colour pixel; the A of RGBA8 / BGRA8 is ignored.
enum class ColorFormat { kRgb8, kBgr8, kRgba8, kBgra8 };

// A colour image in host memory: `height` rows of `width` pixels, row r starting at byte
// r * row_stride of `pixels`. pixels must hold (height - 1) * row_stride + width * bytes per pixel.
struct ColorImage {
  int width = 0, height = 0;
  std::span<const uint8_t> pixels;
  ColorFormat format = ColorFormat::kRgb8;
  size_t row_stride = 0;  // bytes from one row to the next; 0: width x bytes per pixel
};

enum class DepthType { kU16, kF32 };

// A depth image in host memory: u16 values (`pixels`) or floats (`values`), exactly one of them
// non-empty. Either is in units of 1 / depth_scale metres (the depth_scale of estimate()): raw
// sensor units for u16 (1000 for millimetres), and for floats usually metres with depth_scale 1.
// Zero, negative, NaN and infinite values mean no measurement. row_stride is in bytes (a multiple
// of the value's size); 0: packed rows.
struct DepthImage {
  int width = 0, height = 0;
  std::span<const uint16_t> pixels;
  size_t row_stride = 0;
  std::span<const float> values{};

  static DepthImage from_floats(int width, int height, std::span<const float> values,
                                size_t row_stride = 0) {
    return {width, height, {}, row_stride, values};
  }
  DepthType type() const { return values.empty() ? DepthType::kU16 : DepthType::kF32; }
};

// A class id per pixel of the frame (0: background, 1..: the model's classes), u16, `height` rows
// of `width` values, row r at byte r * row_stride (0: packed). Given masks to vote within
// (EstimatorOptions::labels_from_frame) in place of the network's segmentation.
struct LabelImage {
  int width = 0, height = 0;
  std::span<const uint16_t> pixels;
  size_t row_stride = 0;
};

// One RGB-D frame: colour and depth of the same size and viewpoint, the camera's intrinsics at that
// size, and depth_scale, the depth units per metre (YCB-Video 10000, LineMOD 1000, a BOP dataset
// 1000 / its depth_scale, float metres 1). `labels` only with EstimatorOptions::labels_from_frame,
// and then of the colour image's size.
struct Frame {
  ColorImage color;
  DepthImage depth;
  CameraIntrinsics camera;
  float depth_scale = 0;
  LabelImage labels{};
};

enum class MeanShiftMode {
  kAuto,      // kDensest on CPU Vulkan devices (lavapipe), kOfficial on GPUs
  kOfficial,  // PVN3D's rule: every vote moves until the largest shift is below 1e-3 bandwidth
  kDensest,   // only the seed that becomes the mode moves: modes within micrometres, far cheaper
};

// How the network stores its features (activations and weights); arithmetic is fp32 in both.
enum class Precision {
  kAuto,  // fp32 on CPU Vulkan devices (lavapipe), fp16 on GPUs with 16-bit storage buffers
  kFp32,
  kFp16,  // half the bytes moved; needs storageBuffer16BitAccess (std::runtime_error without it)
};

// The confidence below which a pose is not reported by default (EstimatorOptions::min_confidence),
// chosen on synthetic frames (bench/RESULTS.md, "Poses an app can trust").
inline constexpr double kDefaultMinConfidence = 0.2;

struct EstimatorOptions {
  // Device index or name substring; empty: $PVN3D_DEVICE, else discrete > integrated > CPU.
  // Ignored when the estimator is given a Device.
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
  // fp16 rounds every stored feature to half precision: on the shipped model's held-out frames
  // its poses' ADD-S AUC stays within 0.5 of fp32's (bench/RESULTS.md, "fp16 features").
  Precision precision = Precision::kAuto;
  // Point-to-point ICP of each pose against the object's model points (object frame, metres),
  // icp_model_points[class_id]; classes left empty are not refined.
  bool icp = false;
  int icp_iterations = 8;
  std::vector<std::vector<std::array<float, 3>>> icp_model_points;
  // Poses whose confidence (ObjectPose::confidence) is below this are not reported; 0 keeps all.
  double min_confidence = kDefaultMinConfidence;
  // Vote within the classes of Frame::labels (every frame must carry them) instead of the
  // network's predicted segmentation: PVN3D's evaluation "with ground truth segmentation" (the
  // paper's Table 2), which separates segmentation errors from voting errors. Each sampled point
  // takes the label of the frame pixel its depth came from. A label of the model's number of
  // classes or more is refused (std::invalid_argument naming the pixel). Host frames only.
  bool labels_from_frame = false;
  // Seeds the uniform random choice of sampled pixels.
  uint32_t sample_seed = 0;
  // Frames submitted and not yet waited for, 1 to 4. Each costs a copy of the staging memory
  // (the frame's bytes and the read-back), not of the network's memory.
  int frames_in_flight = 2;
  // The largest frame, in pixels, the estimator accepts (1920 x 1440 by default): the device
  // keeps room for one frame this large at 4 bytes per pixel for colour and for depth.
  int64_t max_frame_pixels = 1920 * 1440;
  // How long a frame may take on the device before wait() gives up with a VulkanError
  // (VK_TIMEOUT) and the estimator is failed: a hung GPU never ends. 10 minutes by default
  // (a full-size network takes seconds on software Vulkan). It bounds frames, not the warm-up
  // (warm_up below), which compiles the shaders and waits at least the default.
  uint64_t device_timeout_ms = 600000;
  // GPU timestamps around every node (see node_times()); costs a little per frame.
  bool profile = false;
  // Turn on VK_LAYER_KHRONOS_validation (also $PVN3D_VALIDATION=1). Ignored with a Device.
  bool validation = false;
  // Run one frame with no valid depth at construction, so that the first estimate() pays no
  // shader compilation: software Vulkan (lavapipe) compiles a pipeline's code at its first
  // dispatch, not when the pipeline is created (bench/RESULTS.md, "Time to first pose"). It costs
  // construction one frame's device time (seconds for the full model on lavapipe); apps that make
  // many estimators of one model on one Device may warm only the first (the others reuse its
  // pipelines, compiled by then). Results do not depend on it.
  bool warm_up = true;
};

// ObjectPose is a plain struct: fields may be added in later versions.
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
  double upload_ms = 0;   // the frame into host-visible memory (in submit())
  double device_ms = 0;   // submission to completion: preprocessing, network, voting, and the
                          // time the frame queued behind earlier ones
  double fitting_ms = 0;  // read-back of the voted keypoints and the least-squares fits
  double icp_ms = 0;      // ICP (device and host), when enabled
  double total_ms = 0;    // from the start of submit() to the end of wait()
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

// Names one submitted frame of one estimator. Tickets count up from 1 per estimator.
struct Ticket {
  uint64_t id = 0;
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

// What construction did beyond building (EstimatorOptions::warm_up).
struct StartupSummary {
  int warm_up_frames = 0;  // frames run at construction: 1 with warm_up, else 0
  double warm_up_ms = 0;   // the warm-up's wall time (with ICP on, its one run included)
};

struct MemorySummary {
  size_t activation_bytes = 0;        // planned, after reuse
  size_t activation_naive_bytes = 0;  // without reuse
  size_t constant_bytes = 0;
  size_t staging_bytes = 0;  // host-visible copies of inputs and outputs, all frames in flight
};

// A Vulkan device that estimators share (for example one per thread): a shared handle, cheap to
// copy; the device lives while any copy or any estimator on it does. An empty Device (the
// default) makes each estimator open its own.
class PVN3D_API Device {
 public:
  struct Impl;  // internal
  Device() = default;
  explicit Device(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  explicit operator bool() const { return impl_ != nullptr; }
  // The device's name ("llvmpipe (LLVM 15.0.6, 256 bits)"); throws StateError when empty.
  std::string name() const;
  const std::shared_ptr<Impl>& impl() const { return impl_; }

 private:
  std::shared_ptr<Impl> impl_;
};

struct DeviceOptions {
  // Index or name substring; empty: $PVN3D_DEVICE, else discrete > integrated > virtual > CPU.
  std::string device;
  // Turn on VK_LAYER_KHRONOS_validation (also $PVN3D_VALIDATION=1).
  bool validation = false;
  // Device memory the estimators on it may use, in bytes (0: the device's own size); a model
  // that does not fit is refused when its estimator is made, never later.
  uint64_t memory_limit_bytes = 0;
};

PVN3D_API Device open_device(const DeviceOptions& options = {});
PVN3D_API Device open_device(const std::string& device, bool validation = false,
                             uint64_t memory_limit_bytes = 0);

struct VulkanFrame;  // an app's own VkBuffers as a frame (include/pvn3d/vulkan_interop.h)

class PVN3D_API PoseEstimator {
 public:
  explicit PoseEstimator(const std::string& model_path, const EstimatorOptions& options = {});
  // On a shared device (an empty Device: the estimator opens its own).
  PoseEstimator(const std::string& model_path, const EstimatorOptions& options,
                const Device& device);
  ~PoseEstimator();
  PoseEstimator(PoseEstimator&&) noexcept;
  PoseEstimator& operator=(PoseEstimator&&) noexcept;

  // One frame, start to end: submit() + wait().
  FrameResult estimate(const Frame& frame);
  FrameResult estimate(const ColorImage& color, const DepthImage& depth,
                       const CameraIntrinsics& camera, float depth_scale);

  // Checks and uploads the frame and starts it on the device. The frame's memory may be reused as
  // soon as submit() returns. Throws std::invalid_argument when frames_in_flight frames are
  // already submitted and not waited for.
  Ticket submit(const Frame& frame);
  Ticket submit(const ColorImage& color, const DepthImage& depth, const CameraIntrinsics& camera,
                float depth_scale);
  // A frame in the app's own VkBuffers (include/pvn3d/vulkan_interop.h).
  Ticket submit(const VulkanFrame& frame);
  // True once the device has finished the frame (wait() then only reads back and fits).
  bool poll(Ticket ticket);
  // The frame's result, waiting for the device as long as needed (up to device_timeout_ms).
  // Tickets may be waited for in any order; each once.
  FrameResult wait(Ticket ticket);

  const ModelSummary& model() const;
  Device device() const;
  std::string device_name() const;
  // The precision the network runs in: EstimatorOptions::precision with kAuto resolved.
  Precision precision() const;
  MemorySummary memory() const;
  StartupSummary startup() const;
  // Per-node GPU times of the last frame waited for (profile = true), in graph order.
  std::vector<NodeTime> node_times() const;

  struct Impl;  // internal

 private:
  Impl& impl() const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pvn3d
