// PoseEstimator (include/pvn3d/pose_estimator.h): preprocessing, network and voting on one graph,
// compiled once; per frame: upload, replay, read back, fit.
#include "pvn3d/pose_estimator.h"

#include <chrono>
#include <stdexcept>

#include "host/estimator/instance_votes.h"
#include "host/estimator/pose_confidence.h"
#include "host/io/camera_json.h"
#include "host/model_file.h"
#include "host/network.h"
#include "host/pose/icp_refiner.h"
#include "host/pose/post_processor.h"
#include "host/preprocess/preprocessor.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace pvn3d {

namespace {

using Clock = std::chrono::steady_clock;

// Stage tags of the estimator's graph (Graph::set_stage), summed per stage in FrameTimes.
constexpr const char* kStagePreprocess = "preprocess";
constexpr const char* kStageNetwork = "network";
constexpr const char* kStageVoting = "voting";

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

ContextOptions context_options(const std::string& device, bool validation) {
  ContextOptions o = ContextOptions::from_environment();
  if (!device.empty()) {
    o.device = device;
    o.device_origin = "EstimatorOptions::device";
  }
  o.validation = o.validation || validation;
  return o;
}

NetworkConfig effective_config(const Model& model, const EstimatorOptions& options) {
  NetworkConfig c = model.config;
  if (options.num_points < 0) throw std::invalid_argument("num_points must not be negative");
  if (options.num_points > 0) {
    if (options.num_points < c.pointnet.sa.front().npoint)
      throw std::invalid_argument("num_points = " + std::to_string(options.num_points) +
                                  " is fewer than the network's first " +
                                  std::to_string(c.pointnet.sa.front().npoint) + " centres");
    if (options.num_points > max_points(model.input))
      throw std::invalid_argument(
          "num_points = " + std::to_string(options.num_points) + " is more than the " +
          std::to_string(max_points(model.input)) + " this model supports" +
          (model.input.normals == NormalsMode::kSampled ? " (normals on the sampled points)" : ""));
    c.num_points = options.num_points;
  }
  c.validate();
  return c;
}

pose::PostProcessOptions post_options(const EstimatorOptions& o, const DeviceInfo& device,
                                      int num_points) {
  pose::PostProcessOptions p;
  p.multi_instance = o.multi_instance;
  if (o.min_instance_votes < 0)
    throw std::invalid_argument("min_instance_votes must not be negative");
  p.min_votes = instance_vote_threshold(o.min_instance_votes, num_points);
  p.max_instances_per_class = o.max_instances_per_class;
  const bool densest = o.mean_shift == MeanShiftMode::kDensest ||
                       (o.mean_shift == MeanShiftMode::kAuto && device.is_cpu());
  p.mean_shift_seeds = densest ? kernels::MeanShiftSeeds::kDensest : kernels::MeanShiftSeeds::kAll;
  return p;
}

std::array<double, 3> to_array(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

std::shared_ptr<Context> open_device(const std::string& device, bool validation,
                                     uint64_t memory_limit_bytes) {
  ContextOptions o = context_options(device, validation);
  o.device_memory_limit = memory_limit_bytes;
  return std::make_shared<Context>(o);
}

struct PoseEstimator::Impl {
  std::shared_ptr<Context> ctx;
  Model model;
  NetworkConfig config;
  EstimatorOptions options;
  ModelSummary summary;
  std::unique_ptr<preprocess::Preprocessor> pre;
  std::unique_ptr<pose::PostProcessor> post;
  std::unique_ptr<Plan> plan;
  std::unique_ptr<pose::IcpRefiner> icp;

  Impl(const std::string& path, const EstimatorOptions& o, std::shared_ptr<Context> c)
      : ctx(std::move(c)), model(load_model(path)), config(effective_config(model, o)), options(o) {
    if (!(o.min_confidence >= 0 && o.min_confidence <= 1))
      throw std::invalid_argument("min_confidence = " + std::to_string(o.min_confidence) +
                                  " is not in [0, 1]");
    if (!ctx) ctx = open_device(o.device, o.validation);
    summary.config = config.name;
    summary.width = config.width;
    summary.height = config.height;
    summary.num_points = config.num_points;
    summary.classes = model.classes;
    summary.parameters = model.parameter_count();
    summary.source = model.source;
    for (const ObjectInfo& o : model.objects)
      summary.objects.push_back(
          {o.name, o.keypoints, o.corners, o.center, o.radius, o.diameter, o.symmetric});

    preprocess::PreprocessOptions pre_options;
    pre_options.sample_seed = o.sample_seed;
    pre = std::make_unique<preprocess::Preprocessor>(config, model.input, pre_options);
    post = std::make_unique<pose::PostProcessor>(config, model.objects, model.voting,
                                                 post_options(o, ctx->info(), config.num_points));
    Graph g;
    g.set_stage(kStagePreprocess);
    const preprocess::PreprocessTensors in = pre->build(g, "input");
    g.set_stage(kStageNetwork);
    const NetworkTensors net = build_network(g, config, model.weights, in.rgb, in.cloud, in.choose,
                                             network_options_for(*ctx));
    g.set_stage(kStageVoting);
    post->build(g, {net.heads.seg, net.heads.kp, net.heads.ctr, in.xyz}, "pose");
    // The weights are on the device once the plan exists; the host copy is not needed again.
    model.weights = WeightStore();
    plan = std::make_unique<Plan>(*ctx, std::move(g), PlanOptions{.profile = o.profile});
    pre->initialize(*plan);

    if (o.icp) {
      std::vector<std::vector<Eigen::Vector3f>> points(static_cast<size_t>(config.num_classes));
      if (o.icp_model_points.size() > points.size())
        throw std::invalid_argument("icp_model_points has " +
                                    std::to_string(o.icp_model_points.size()) +
                                    " classes, the model " + std::to_string(points.size()));
      for (size_t c = 0; c < o.icp_model_points.size(); ++c)
        for (const auto& p : o.icp_model_points[c])
          points[c].emplace_back(p[0], p[1], p[2]);
      icp = std::make_unique<pose::IcpRefiner>(*ctx, points, config.num_points, post->per_class(),
                                               pose::IcpOptions{.iterations = o.icp_iterations});
    }
  }

  static std::span<const float> instance_points(const pose::InstancePoints& points,
                                                const pose::InstancePose& p) {
    const size_t slot = static_cast<size_t>(p.class_id * points.per_class + p.instance);
    if (slot + 1 >= points.offsets.size()) return {};
    const auto begin = static_cast<size_t>(points.offsets[slot]) * 4,
               end = static_cast<size_t>(points.offsets[slot + 1]) * 4;
    if (begin > end || end > points.points.size()) return {};
    return std::span<const float>(points.points).subspan(begin, end - begin);
  }

  ObjectPose object_pose(const pose::InstancePose& p, const DepthImage& depth,
                         const CameraIntrinsics& k, float depth_scale, int valid_pixels,
                         std::span<const float> instance_points) const {
    ObjectPose o;
    o.class_id = p.class_id;
    o.class_name = model.classes.at(static_cast<size_t>(p.class_id));
    o.instance = p.instance;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        o.rotation[i][j] = p.pose.rotation(i, j);
    o.translation = to_array(p.pose.translation);
    o.points = p.num_points;
    o.inliers = p.num_inliers;
    o.score = p.num_points > 0 ? static_cast<double>(p.num_inliers) / p.num_points : 0.0;
    o.center = to_array(p.center);
    for (const auto& kp : p.keypoints)
      o.keypoints.push_back(to_array(kp));
    o.fit_rmse = p.fit_rmse;
    const PoseConfidence c = pose_confidence(
        model.objects.at(static_cast<size_t>(p.class_id - 1)), p.pose,
        {p.num_points, p.num_inliers, p.fit_rmse, config.num_points, valid_pixels, instance_points},
        {depth.width, depth.height, depth.pixels, depth_scale, k.fx, k.fy, k.cx, k.cy});
    o.confidence = c.confidence;
    for (size_t i = 0; i < c.features.size(); ++i)
      o.evidence.features.emplace_back(kConfidenceFeatureNames[i], c.features[i]);
    o.evidence.expected_points = c.expected_points;
    o.evidence.surface_agreeing = c.surface_agreeing;
    o.evidence.surface_contradicted = c.surface_contradicted;
    o.evidence.surface_occluded = c.surface_occluded;
    o.evidence.points_explained = c.points_explained;
    o.evidence.points_checked = c.points_checked;
    o.evidence.surface_checked = c.surface_checked;
    return o;
  }

  void check_sizes(const RgbImage& rgb, const DepthImage& depth) const {
    auto check = [&](int w, int h, size_t n, size_t per_pixel, const char* what) {
      if (w != config.width || h != config.height)
        throw std::invalid_argument(std::string(what) + " is " + std::to_string(w) + " x " +
                                    std::to_string(h) + " but the model takes " +
                                    std::to_string(config.width) + " x " +
                                    std::to_string(config.height));
      if (n != static_cast<size_t>(w) * h * per_pixel)
        throw std::invalid_argument(std::string(what) + " holds " + std::to_string(n) +
                                    " values, " + std::to_string(w) + " x " + std::to_string(h) +
                                    " x " + std::to_string(per_pixel) + " expected");
    };
    check(rgb.width, rgb.height, rgb.pixels.size(), 3, "the RGB image");
    check(depth.width, depth.height, depth.pixels.size(), 1, "the depth image");
  }

  FrameResult estimate(const RgbImage& rgb, const DepthImage& depth, const CameraIntrinsics& k,
                       float depth_scale) {
    const auto t_start = Clock::now();
    check_sizes(rgb, depth);
    // Finite, positive but absurd intrinsics or depth scales gave a "usable" frame with no object.
    const std::string implausible =
        implausible_camera(k.fx, k.fy, k.cx, k.cy, depth_scale, config.width, config.height);
    if (!implausible.empty()) throw std::invalid_argument("camera: " + implausible);
    FrameResult r;
    auto t = Clock::now();
    pre->set_frame(*plan, rgb.pixels, depth.pixels, {k.fx, k.fy, k.cx, k.cy}, depth_scale);
    r.times.upload_ms = ms_since(t);

    t = Clock::now();
    plan->run();
    r.times.device_ms = ms_since(t);

    t = Clock::now();
    const preprocess::FrameInfo info = pre->read_info(*plan);
    r.valid_points = info.valid_points;
    r.usable = info.usable;
    r.reason = info.reason;
    std::vector<pose::InstancePose> poses;
    if (info.usable) poses = post->read(*plan);  // reads back the modes and fits (Kabsch)
    r.times.fitting_ms = ms_since(t);

    // The instances' points: for ICP and for the confidence's points term (which judges the
    // poses as ICP leaves them).
    pose::InstancePoints points;
    if (!poses.empty()) points = post->read_points(*plan);
    if (icp && !poses.empty()) {
      t = Clock::now();
      icp->refine(points, poses);
      r.times.icp_ms = ms_since(t);
    }
    std::vector<ObjectPose> found;
    for (const pose::InstancePose& p : poses) {
      const std::span<const float> mine = instance_points(points, p);
      found.push_back(object_pose(p, depth, k, depth_scale, r.valid_points, mine));
    }
    for (ObjectPose& o : found) {
      if (o.confidence < options.min_confidence) {
        ++r.low_confidence;
        continue;
      }
      r.objects.push_back(std::move(o));
    }
    if (options.profile) {
      for (const NodeProfile& n : plan->profile()) {
        if (n.stage == kStagePreprocess)
          r.times.preprocess_ms += n.ms;
        else if (n.stage == kStageVoting)
          r.times.voting_ms += n.ms;
        else
          r.times.network_ms += n.ms;
      }
    }
    r.times.total_ms = ms_since(t_start);
    return r;
  }
};

PoseEstimator::PoseEstimator(const std::string& model_path, const EstimatorOptions& options)
    : PoseEstimator(model_path, options, nullptr) {}

PoseEstimator::PoseEstimator(const std::string& model_path, const EstimatorOptions& options,
                             std::shared_ptr<Context> device)
    : impl_(std::make_unique<Impl>(model_path, options, std::move(device))) {}

PoseEstimator::~PoseEstimator() = default;
PoseEstimator::PoseEstimator(PoseEstimator&&) noexcept = default;
PoseEstimator& PoseEstimator::operator=(PoseEstimator&&) noexcept = default;

FrameResult PoseEstimator::estimate(const RgbImage& rgb, const DepthImage& depth,
                                    const CameraIntrinsics& k, float depth_scale) {
  return impl_->estimate(rgb, depth, k, depth_scale);
}

const ModelSummary& PoseEstimator::model() const {
  return impl_->summary;
}

std::string PoseEstimator::device_name() const {
  return impl_->ctx->info().name;
}

MemorySummary PoseEstimator::memory() const {
  const MemoryReport& m = impl_->plan->memory();
  return {m.planned_bytes, m.naive_bytes, m.constant_bytes, m.staging_bytes};
}

std::vector<NodeTime> PoseEstimator::node_times() const {
  std::vector<NodeTime> out;
  for (const NodeProfile& n : impl_->plan->profile())
    out.push_back({n.name, n.type, n.ms, n.flops});
  return out;
}

}  // namespace pvn3d
