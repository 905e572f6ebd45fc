// PoseEstimator (include/pvn3d/pose_estimator.h): preprocessing, network and voting on one graph,
// compiled once; per frame: upload, submit, and on wait() read back and fit.
#include "pvn3d/pose_estimator.h"

#include <algorithm>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "host/estimator/device_handle.h"
#include "host/estimator/estimator_impl.h"
#include "host/estimator/frame_layouts.h"
#include "host/estimator/instance_votes.h"
#include "host/io/camera_json.h"
#include "host/network.h"

namespace pvn3d {

namespace {

using Clock = std::chrono::steady_clock;

// Stage tags of the estimator's graph (Graph::set_stage), summed per stage in FrameTimes.
constexpr const char* kStagePreprocess = "preprocess";
constexpr const char* kStageNetwork = "network";
constexpr const char* kStageVoting = "voting";

// Bytes per pixel the frame tensors keep room for: RGBA8 colour, f32 depth.
constexpr int64_t kFrameBytesPerPixel = 4;

kernels::Precision kernel_precision(Precision p) {
  switch (p) {
    case Precision::kFp32:
      return kernels::Precision::kFp32;
    case Precision::kFp16:
      return kernels::Precision::kFp16;
    case Precision::kAuto:
      break;
  }
  return kernels::Precision::kAuto;
}

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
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

void check_options(const EstimatorOptions& o) {
  if (o.frames_in_flight < 1 || o.frames_in_flight > 4)
    throw std::invalid_argument("frames_in_flight = " + std::to_string(o.frames_in_flight) +
                                " must be 1 to 4");
  constexpr int64_t kMaxPixels = (int64_t{1} << 31) / kFrameBytesPerPixel - 1;
  if (o.max_frame_pixels < 1 || o.max_frame_pixels > kMaxPixels)
    throw std::invalid_argument("max_frame_pixels = " + std::to_string(o.max_frame_pixels) +
                                " must be 1 to " + std::to_string(kMaxPixels));
  if (!(o.min_confidence >= 0 && o.min_confidence <= 1))
    throw std::invalid_argument("min_confidence = " + std::to_string(o.min_confidence) +
                                " is not in [0, 1]");
  if (o.min_instance_votes < 0)
    throw std::invalid_argument("min_instance_votes = " + std::to_string(o.min_instance_votes) +
                                " must not be negative");
  if (o.device_timeout_ms > UINT64_MAX / 1000000)
    throw std::invalid_argument("device_timeout_ms = " + std::to_string(o.device_timeout_ms) +
                                " is too large to count in nanoseconds");
}

pose::PostProcessOptions post_options(const EstimatorOptions& o, const DeviceInfo& device,
                                      int num_points) {
  pose::PostProcessOptions p;
  p.multi_instance = o.multi_instance;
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

Device device_from_context(std::shared_ptr<Context> context) {
  if (!context) return Device();
  return Device(std::make_shared<Device::Impl>(Device::Impl{std::move(context)}));
}

std::shared_ptr<Context> context_of(const Device& device) {
  return device ? device.impl()->context : nullptr;
}

std::string Device::name() const {
  if (!impl_) throw StateError("this pvn3d::Device is empty: make one with open_device()");
  return impl_->context->info().name;
}

Device open_device(const DeviceOptions& options) {
  ContextOptions o = context_options(options.device, options.validation);
  o.device_origin = "DeviceOptions::device";
  o.device_memory_limit = options.memory_limit_bytes;
  return device_from_context(std::make_shared<Context>(o));
}

Device open_device(const std::string& device, bool validation, uint64_t memory_limit_bytes) {
  return open_device(DeviceOptions{device, validation, memory_limit_bytes});
}

PoseEstimator::Impl::Impl(const std::string& path, const EstimatorOptions& o,
                          std::shared_ptr<Context> c)
    : ctx(std::move(c)), model(load_model(path)), config(effective_config(model, o)), options(o) {
  check_options(o);
  if (!ctx) ctx = std::make_shared<Context>(context_options(o.device, o.validation));
  summary.config = config.name;
  summary.width = config.width;
  summary.height = config.height;
  summary.num_points = config.num_points;
  summary.classes = model.classes;
  summary.parameters = model.parameter_count();
  summary.source = model.source;
  for (const ObjectInfo& obj : model.objects)
    summary.objects.push_back({obj.name, obj.keypoints, obj.corners, obj.center, obj.radius,
                               obj.diameter, obj.symmetric});

  preprocess::PreprocessOptions pre_options;
  pre_options.sample_seed = o.sample_seed;
  pre_options.max_frame_bytes = o.max_frame_pixels * kFrameBytesPerPixel;
  pre_options.output_depth_metres = true;  // the pose confidence's evidence
  pre_options.frame_labels = o.labels_from_frame;
  pre_options.classes = config.num_classes;
  pre = std::make_unique<preprocess::Preprocessor>(config, model.input, pre_options);
  post = std::make_unique<pose::PostProcessor>(config, model.objects, model.voting,
                                               post_options(o, ctx->info(), config.num_points));
  Graph g;
  g.set_stage(kStagePreprocess);
  const preprocess::PreprocessTensors in = pre->build(g, "input");
  g.set_stage(kStageNetwork);
  const NetworkOptions net_options = network_options_for(*ctx, kernel_precision(o.precision));
  precision = net_options.features == DType::kF16 ? Precision::kFp16 : Precision::kFp32;
  const NetworkTensors net =
      build_network(g, config, model.weights, in.rgb, in.cloud, in.choose, net_options);
  g.set_stage(kStageVoting);
  post->build(g, {net.heads.seg, net.heads.kp, net.heads.ctr, in.xyz, in.labels}, "pose");
  // The weights are on the device once the plan exists; the host copy is not needed again.
  model.weights = WeightStore();
  PlanOptions plan_options;
  plan_options.profile = o.profile;
  plan_options.timeout_ns = o.device_timeout_ms * 1000000;
  plan_options.slots = o.frames_in_flight;
  plan_options.streamed_inputs = pre->streamed_inputs();
  plan = std::make_unique<Plan>(*ctx, std::move(g), plan_options);
  for (int s = 0; s < plan->slots(); ++s) {
    plan->select_slot(s);
    pre->initialize(*plan);
  }
  slots.resize(static_cast<size_t>(plan->slots()));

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
  if (o.warm_up) warm_up();
}

void PoseEstimator::Impl::check_usable() const {
  if (!failure.empty())
    throw StateError("this PoseEstimator failed earlier and cannot be used again (" + failure +
                     "); make a new one");
}

int PoseEstimator::Impl::begin_frame(const kernels::FrameLayout& color,
                                     const kernels::FrameLayout& depth, const CameraIntrinsics& k,
                                     float depth_scale) {
  const auto free =
      std::find_if(slots.begin(), slots.end(), [](const Slot& s) { return s.ticket == 0; });
  if (free == slots.end()) {
    std::string tickets;
    for (const Slot& s : slots)
      tickets += (tickets.empty() ? "" : ", ") + std::to_string(s.ticket);
    throw std::invalid_argument(std::to_string(slots.size()) +
                                " frames are in flight already (tickets " + tickets +
                                "): wait() for one before submitting another");
  }
  if (color.width != depth.width || color.height != depth.height)
    throw std::invalid_argument("the colour image is " + std::to_string(color.width) + " x " +
                                std::to_string(color.height) + " but the depth image " +
                                std::to_string(depth.width) + " x " + std::to_string(depth.height));
  if (color.width * color.height > options.max_frame_pixels)
    throw std::invalid_argument("the frame is " + std::to_string(color.width) + " x " +
                                std::to_string(color.height) + " = " +
                                std::to_string(color.width * color.height) +
                                " pixels, more than EstimatorOptions::max_frame_pixels = " +
                                std::to_string(options.max_frame_pixels));
  // Finite, positive but absurd intrinsics or depth scales gave a "usable" frame with no object.
  const std::string implausible =
      implausible_camera(k.fx, k.fy, k.cx, k.cy, depth_scale, static_cast<int>(color.width),
                         static_cast<int>(color.height));
  if (!implausible.empty()) throw std::invalid_argument("camera: " + implausible);
  const int s = static_cast<int>(free - slots.begin());
  plan->select_slot(s);
  slots[static_cast<size_t>(s)].model_camera =
      pre->set_frame_layout(*plan, color, depth, {k.fx, k.fy, k.cx, k.cy}, depth_scale);
  return s;
}

Ticket PoseEstimator::Impl::submit_host(const Frame& f) {
  return guarded([&] {
    const auto start = Clock::now();
    const kernels::FrameLayout color = color_layout(f.color);
    const kernels::FrameLayout depth = depth_layout(f.depth);
    std::optional<kernels::FrameLayout> labels;
    if (options.labels_from_frame) {
      if (f.labels.pixels.empty())
        throw std::invalid_argument(
            "EstimatorOptions::labels_from_frame is on but the frame has no label image "
            "(Frame::labels)");
      labels = label_layout(f.labels, config.num_classes);
      if (labels->width != color.width || labels->height != color.height)
        throw std::invalid_argument("the label image is " + std::to_string(labels->width) + " x " +
                                    std::to_string(labels->height) + " but the colour image " +
                                    std::to_string(color.width) + " x " +
                                    std::to_string(color.height));
    } else if (!f.labels.pixels.empty()) {
      throw std::invalid_argument(
          "the frame has a label image but EstimatorOptions::labels_from_frame is off");
    }
    const int s = begin_frame(color, depth, f.camera, f.depth_scale);
    if (labels) pre->set_label_layout(*plan, *labels);
    // The frames go as they lie in memory, row padding and all: one copy each.
    const auto copy = [&](const std::string& input, const void* data, int64_t bytes) {
      const std::span<std::byte> to = plan->stream_staging(input, static_cast<size_t>(bytes));
      std::memcpy(to.data(), data, to.size());
      return StreamSource{input, VK_NULL_HANDLE, 0, static_cast<VkDeviceSize>(bytes)};
    };
    const void* depth_data = f.depth.type() == DepthType::kU16
                                 ? static_cast<const void*>(f.depth.pixels.data())
                                 : static_cast<const void*>(f.depth.values.data());
    std::vector<StreamSource> streams = {
        copy(pre->color_frame_input(), f.color.pixels.data(), color.bytes()),
        copy(pre->depth_frame_input(), depth_data, depth.bytes())};
    if (labels)
      streams.push_back(copy(pre->label_frame_input(), f.labels.pixels.data(), labels->bytes()));
    const double upload_ms = ms_between(start, Clock::now());
    const Ticket t = submit_slot(s, streams, {});
    slots[static_cast<size_t>(s)].start = start;
    slots[static_cast<size_t>(s)].upload_ms = upload_ms;
    return t;
  });
}

Ticket PoseEstimator::Impl::submit_slot(int s, std::span<const StreamSource> streams,
                                        const SubmitSync& sync) {
  plan->select_slot(s);
  Slot& slot = slots[static_cast<size_t>(s)];
  slot.start = Clock::now();
  slot.upload_ms = 0;
  plan->submit(streams, sync);
  slot.submitted = Clock::now();
  slot.ticket = next_ticket++;
  return Ticket{slot.ticket};
}

int PoseEstimator::Impl::slot_of(Ticket ticket, const char* what) const {
  for (size_t s = 0; s < slots.size(); ++s)
    if (ticket.id != 0 && slots[s].ticket == ticket.id) return static_cast<int>(s);
  throw std::invalid_argument(std::string(what) + ": ticket " + std::to_string(ticket.id) +
                              " is not in flight (already waited for, or not submitted by this "
                              "estimator)");
}

bool PoseEstimator::Impl::poll(Ticket ticket) {
  return guarded([&] {
    plan->select_slot(slot_of(ticket, "poll"));
    return plan->poll();
  });
}

namespace {

// The points segmentation gave instance p (x y z w rows), empty when the read-back holds none.
std::span<const float> instance_points(const pose::InstancePoints& points,
                                       const pose::InstancePose& p) {
  const size_t slot = static_cast<size_t>(p.class_id * points.per_class + p.instance);
  if (slot + 1 >= points.offsets.size()) return {};
  const auto begin = static_cast<size_t>(points.offsets[slot]) * 4,
             end = static_cast<size_t>(points.offsets[slot + 1]) * 4;
  if (begin > end || end > points.points.size()) return {};
  return std::span<const float>(points.points).subspan(begin, end - begin);
}

}  // namespace

std::vector<ObjectPose> PoseEstimator::Impl::to_object_poses(
    const std::vector<pose::InstancePose>& poses, const pose::InstancePoints& points,
    const DepthFrame& depth, int valid_points) const {
  std::vector<ObjectPose> out;
  for (const pose::InstancePose& p : poses) {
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
        {p.num_points, p.num_inliers, p.fit_rmse, static_cast<int>(config.num_points), valid_points,
         instance_points(points, p)},
        depth);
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
    out.push_back(std::move(o));
  }
  return out;
}

FrameResult PoseEstimator::Impl::wait(Ticket ticket) {
  return guarded([&] {
    const int s = slot_of(ticket, "wait");
    Slot& slot = slots[static_cast<size_t>(s)];
    plan->select_slot(s);
    plan->wait();
    FrameResult r;
    auto t = Clock::now();
    r.times.upload_ms = slot.upload_ms;
    r.times.device_ms = ms_between(slot.submitted, t);
    const preprocess::FrameInfo info = pre->read_info(*plan);
    r.valid_points = info.valid_points;
    r.usable = info.usable;
    r.reason = info.reason;
    std::vector<pose::InstancePose> poses;
    if (info.usable) poses = post->read(*plan);  // reads back the modes and fits (Kabsch)
    const auto fitted = Clock::now();
    r.times.fitting_ms = ms_between(t, fitted);
    // The instances' points: for ICP and for the confidence's points term (which judges the
    // poses as ICP leaves them).
    pose::InstancePoints points;
    if (!poses.empty()) points = post->read_points(*plan);
    if (icp && !poses.empty()) {
      icp->refine(points, poses);
      r.times.icp_ms = ms_between(fitted, Clock::now());
    }
    if (!poses.empty()) pre->read_depth_metres(*plan, depth_metres);
    const kernels::Intrinsics& k = slot.model_camera;
    const DepthFrame depth{static_cast<int>(config.width),
                           static_cast<int>(config.height),
                           depth_metres,
                           k.fx,
                           k.fy,
                           k.cx,
                           k.cy};
    for (ObjectPose& o : to_object_poses(poses, points, depth, r.valid_points)) {
      if (o.confidence < options.min_confidence) {
        ++r.low_confidence;
        continue;
      }
      r.objects.push_back(std::move(o));
    }
    if (options.profile) {
      last_nodes.clear();
      for (const NodeProfile& n : plan->profile()) {
        if (n.stage == kStagePreprocess)
          r.times.preprocess_ms += n.ms;
        else if (n.stage == kStageVoting)
          r.times.voting_ms += n.ms;
        else
          r.times.network_ms += n.ms;
        last_nodes.push_back({n.name, n.type, n.ms, n.flops});
      }
    }
    slot.ticket = 0;
    r.times.total_ms = ms_between(slot.start, Clock::now());
    return r;
  });
}

PoseEstimator::PoseEstimator(const std::string& model_path, const EstimatorOptions& options)
    : PoseEstimator(model_path, options, Device()) {}

PoseEstimator::PoseEstimator(const std::string& model_path, const EstimatorOptions& options,
                             const Device& device)
    : impl_(std::make_unique<Impl>(model_path, options, context_of(device))) {}

PoseEstimator::~PoseEstimator() = default;
PoseEstimator::PoseEstimator(PoseEstimator&&) noexcept = default;
PoseEstimator& PoseEstimator::operator=(PoseEstimator&&) noexcept = default;

PoseEstimator::Impl& PoseEstimator::impl() const {
  if (!impl_)
    throw StateError(
        "this PoseEstimator was moved from: it holds no model or device any more; use the "
        "estimator it was moved to");
  return *impl_;
}

FrameResult PoseEstimator::estimate(const Frame& frame) {
  return wait(submit(frame));
}

FrameResult PoseEstimator::estimate(const ColorImage& color, const DepthImage& depth,
                                    const CameraIntrinsics& camera, float depth_scale) {
  return estimate(Frame{color, depth, camera, depth_scale});
}

Ticket PoseEstimator::submit(const Frame& frame) {
  return impl().submit_host(frame);
}

Ticket PoseEstimator::submit(const ColorImage& color, const DepthImage& depth,
                             const CameraIntrinsics& camera, float depth_scale) {
  return submit(Frame{color, depth, camera, depth_scale});
}

bool PoseEstimator::poll(Ticket ticket) {
  return impl().poll(ticket);
}

FrameResult PoseEstimator::wait(Ticket ticket) {
  return impl().wait(ticket);
}

const ModelSummary& PoseEstimator::model() const {
  return impl().summary;
}

Device PoseEstimator::device() const {
  return device_from_context(impl().ctx);
}

std::string PoseEstimator::device_name() const {
  return impl().ctx->info().name;
}

Precision PoseEstimator::precision() const {
  return impl().precision;
}

MemorySummary PoseEstimator::memory() const {
  const MemoryReport& m = impl().plan->memory();
  return {m.planned_bytes, m.naive_bytes, m.constant_bytes, m.staging_bytes};
}

StartupSummary PoseEstimator::startup() const {
  return impl().startup;
}

std::vector<NodeTime> PoseEstimator::node_times() const {
  return impl().last_nodes;
}

const char* version() noexcept {
  return PVN3D_VERSION_STRING;
}

}  // namespace pvn3d
