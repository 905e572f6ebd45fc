// Tracker (include/pvn3d/tracker.h): seeded by a detection; per frame, one submission of the ICP
// graph (host/tracker/track_graph.h) over every tracked object, then the verdicts on the host.
#include "pvn3d/tracker.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "host/estimator/device_handle.h"
#include "host/io/camera_json.h"
#include "host/tracker/seed_check.h"
#include "host/tracker/track_assessment.h"
#include "host/tracker/track_graph.h"
#include "kernels/camera.h"
#include "kernels/image_ops.h"
#include "kernels/track_icp.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace pvn3d {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("TrackerOptions: " + what);
}

tracker::TrackModel checked_model(const TrackerOptions& o, size_t classes) {
  require(!o.model_points.empty(), "model_points is empty (the tracker needs each class's points)");
  require(o.model_points.size() <= classes, "model_points has " +
                                                std::to_string(o.model_points.size()) +
                                                " classes, the model " + std::to_string(classes));
  require(o.model_normals.empty() || o.model_normals.size() == o.model_points.size(),
          "model_normals has " + std::to_string(o.model_normals.size()) +
              " classes, model_points " + std::to_string(o.model_points.size()));
  tracker::TrackModel m;
  m.points.assign(classes, {});
  m.normals.assign(classes, {});
  bool any = false;
  for (size_t c = 1; c < o.model_points.size(); ++c) {
    const auto& p = o.model_points[c];
    const std::string name = "class " + std::to_string(c);
    require(static_cast<int64_t>(p.size()) <= kernels::kTrackMaxModelPoints,
            name + " has " + std::to_string(p.size()) + " model points, more than " +
                std::to_string(kernels::kTrackMaxModelPoints));
    for (const auto& v : p)
      require(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]),
              name + " has a non-finite model point");
    m.points[c] = p;
    any = any || !p.empty();
    if (o.model_normals.empty() || o.model_normals[c].empty()) continue;
    const auto& n = o.model_normals[c];
    require(n.size() == p.size(), name + " has " + std::to_string(n.size()) + " normals for " +
                                      std::to_string(p.size()) + " points");
    for (const auto& v : n) {
      const double len = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
      require(std::abs(len - 1) < 1e-2, name + " has a normal of length " + std::to_string(len) +
                                            " (normals must be unit vectors)");
    }
    m.normals[c] = n;
  }
  require(any, "model_points holds no point for any class");
  return m;
}

}  // namespace

const char* track_loss_name(TrackLoss loss) {
  switch (loss) {
    case TrackLoss::kNone:
      return "none";
    case TrackLoss::kLowConfidence:
      return "low confidence";
    case TrackLoss::kLeftView:
      return "left the view";
    case TrackLoss::kNoDepth:
      return "no depth";
    case TrackLoss::kInvalidPose:
      return "invalid pose";
  }
  return "?";
}

struct Tracker::Impl {
  struct Track {
    tracker::SeedObject pose;
    int frames = 0;
  };
  // A detected pose against tracks[track] (SeedMode::kKeepBetter) until the next track().
  struct Challenger {
    Track track;
    size_t against = 0;
  };

  std::shared_ptr<Context> ctx;
  TrackerOptions options;
  std::vector<std::string> classes;
  std::vector<bool> has_model;
  int width = 0, height = 0;
  std::unique_ptr<Plan> plan;
  std::vector<Track> tracks;
  std::vector<Challenger> challengers;
  int frames_since_seed = 0;
  bool needs = true;

  Impl(const ModelSummary& model, const TrackerOptions& o, std::shared_ptr<Context> c)
      : ctx(std::move(c)), options(o), classes(model.classes) {
    require(classes.size() >= 2, "the model has no object classes");
    width = o.width > 0 ? o.width : model.width;
    height = o.height > 0 ? o.height : model.height;
    require((o.width == 0) == (o.height == 0), "set both width and height, or neither");
    require(width > 0 && height > 0 && width <= 16384 && height <= 16384,
            "the frame size must be in 1..16384, got " + std::to_string(width) + " x " +
                std::to_string(height));
    require(o.max_objects >= 1 && o.max_objects <= 256, "max_objects must be in 1..256");
    require(o.iterations >= 1 && o.iterations <= 50, "iterations must be in 1..50");
    require(o.gate > 0 && o.gate <= 1, "gate must be in (0, 1] metres");
    require(o.initial_gate >= o.gate && o.initial_gate <= 1,
            "initial_gate must be in [gate, 1] metres");
    require(o.depth_edge > 0 && std::isfinite(o.depth_edge), "depth_edge must be positive");
    require(o.min_confidence >= 0 && o.min_confidence <= 1, "min_confidence must be in [0, 1]");
    require(o.min_view_fraction >= 0 && o.min_view_fraction <= 1,
            "min_view_fraction must be in [0, 1]");
    require(o.redetect_every >= 0, "redetect_every must not be negative");
    const tracker::TrackModel m = checked_model(o, classes.size());
    has_model.assign(classes.size(), false);
    for (size_t c = 1; c < classes.size(); ++c)
      has_model[c] = !m.points[c].empty();
    if (!ctx) ctx = context_of(open_device(o.device, o.validation));
    tracker::TrackGraphOptions g;
    g.width = width;
    g.height = height;
    g.slots = o.max_objects;
    g.iterations = o.iterations;
    g.initial_gate = o.initial_gate;
    g.gate = o.gate;
    g.depth_edge = o.depth_edge;
    g.model_normals = o.fit_model_normals;
    plan = std::make_unique<Plan>(*ctx, tracker::build_track_graph(g, m));
  }

  void seed(const FrameResult& detection, SeedMode mode) {
    std::vector<tracker::SeedObject> objects =
        tracker::checked_seed(detection, classes, has_model, options.max_objects);
    challengers.clear();
    if (mode == SeedMode::kReplace) tracks.clear();
    // Each detected object challenges the nearest tracked object of its class not challenged yet,
    // else is a new track.
    std::vector<bool> challenged(tracks.size(), false);
    std::vector<Track> added;
    for (const auto& o : objects) {
      size_t best = tracks.size();
      double best_d = 0;
      for (size_t t = 0; t < tracks.size(); ++t) {
        if (challenged[t] || tracks[t].pose.class_id != o.class_id) continue;
        const double d = (tracks[t].pose.translation - o.translation).norm();
        if (best == tracks.size() || d < best_d) best = t, best_d = d;
      }
      if (best < tracks.size()) {
        challenged[best] = true;
        challengers.push_back({{o, 0}, best});
      } else {
        added.push_back({o, 0});
      }
    }
    for (Track& t : added)
      if (tracks.size() < static_cast<size_t>(options.max_objects)) tracks.push_back(std::move(t));
    while (tracks.size() + challengers.size() > static_cast<size_t>(options.max_objects))
      challengers.pop_back();
    frames_since_seed = 0;
    needs = tracks.empty();
  }

  void check_frame(const DepthImage& depth, const CameraIntrinsics& k, float depth_scale) const {
    if (depth.width != width || depth.height != height)
      throw std::invalid_argument("the depth image is " + std::to_string(depth.width) + " x " +
                                  std::to_string(depth.height) + " but the tracker takes " +
                                  std::to_string(width) + " x " + std::to_string(height));
    if (depth.pixels.size() != static_cast<size_t>(width) * height)
      throw std::invalid_argument("the depth image holds " + std::to_string(depth.pixels.size()) +
                                  " values, " + std::to_string(width) + " x " +
                                  std::to_string(height) + " expected");
    const std::string implausible =
        implausible_camera(k.fx, k.fy, k.cx, k.cy, depth_scale, width, height);
    if (!implausible.empty()) throw std::invalid_argument("camera: " + implausible);
  }

  TrackedObject report(const Track& t, const tracker::TrackAssessment& a) const {
    TrackedObject o;
    o.class_id = t.pose.class_id;
    o.class_name = classes[t.pose.class_id];
    o.instance = t.pose.instance;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        o.rotation[i][j] = t.pose.rotation(i, j);
      o.translation[i] = t.pose.translation[i];
    }
    o.lost = a.loss != TrackLoss::kNone;
    o.loss = a.loss;
    o.confidence = a.confidence;
    o.view_fraction = a.view_fraction;
    o.rms_residual = a.rms_residual;
    o.inliers = a.inliers;
    o.in_view = a.in_view;
    o.frames_tracked = t.frames;
    return o;
  }

  TrackResult track(const DepthImage& depth, const CameraIntrinsics& k, float depth_scale) {
    const auto t_start = Clock::now();
    check_frame(depth, k, depth_scale);
    TrackResult r;
    ++frames_since_seed;
    std::vector<std::string> lost;
    if (!tracks.empty()) {
      size_t valid = 0;
      for (uint16_t d : depth.pixels)
        valid += d != 0;
      if (valid == 0) {
        for (const Track& t : tracks) {
          tracker::TrackAssessment a;
          a.loss = TrackLoss::kNoDepth;
          r.objects.push_back(report(t, a));
          lost.push_back(classes[t.pose.class_id] + " (no depth in the frame)");
        }
        tracks.clear();
        challengers.clear();
      } else {
        refine(depth, k, depth_scale, r, lost);
      }
    }
    r.frames_since_detection = frames_since_seed;
    if (!lost.empty()) {
      r.detection_reason = "lost " + lost.front();
      for (size_t i = 1; i < lost.size(); ++i)
        r.detection_reason += ", " + lost[i];
    } else if (tracks.empty()) {
      r.detection_reason = "nothing is tracked";
    } else if (options.redetect_every > 0 && frames_since_seed >= options.redetect_every) {
      r.detection_reason = std::to_string(frames_since_seed) + " frames since the last detection";
    }
    r.needs_detection = !r.detection_reason.empty();
    needs = r.needs_detection;
    r.times.total_ms = ms_since(t_start);
    return r;
  }

  // Whether assessment x beats y: not lost against lost, else the higher confidence, then the
  // smaller residual.
  static bool better(const tracker::TrackAssessment& x, const tracker::TrackAssessment& y) {
    const bool x_ok = x.loss == TrackLoss::kNone, y_ok = y.loss == TrackLoss::kNone;
    if (x_ok != y_ok) return x_ok;
    if (x.confidence != y.confidence) return x.confidence > y.confidence;
    return x.rms_residual < y.rms_residual;
  }

  void refine(const DepthImage& depth, const CameraIntrinsics& k, float depth_scale, TrackResult& r,
              std::vector<std::string>& lost) {
    auto t = Clock::now();
    std::vector<float> poses(static_cast<size_t>(options.max_objects) * kernels::kTrackPoseWords,
                             0.0f);
    // Slots: the tracks, then the challengers.
    std::vector<const Track*> slots;
    for (const Track& t : tracks)
      slots.push_back(&t);
    for (const Challenger& c : challengers)
      slots.push_back(&c.track);
    for (size_t s = 0; s < slots.size(); ++s) {
      float* w = &poses[s * kernels::kTrackPoseWords];
      const tracker::SeedObject& p = slots[s]->pose;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
          w[3 * i + j] = static_cast<float>(p.rotation(i, j));
        w[9 + i] = static_cast<float>(p.translation[i]);
      }
      w[12] = 1;
      w[13] = static_cast<float>(p.class_id);
    }
    plan->set_input("depth", kernels::pack_u16(depth.pixels));
    plan->set_input("camera", kernels::camera_tensor({k.fx, k.fy, k.cx, k.cy}, depth_scale));
    plan->set_input("poses", poses);
    r.times.upload_ms = ms_since(t);
    t = Clock::now();
    plan->run();
    r.times.device_ms = ms_since(t);
    plan->read_output("poses", poses);
    std::vector<float> sums(static_cast<size_t>(options.max_objects) * kernels::kTrackSumWords);
    plan->read_output("sums", sums);
    struct Refined {
      Track next;
      tracker::TrackAssessment a;
    };
    std::vector<Refined> refined;
    for (size_t s = 0; s < slots.size(); ++s) {
      Track next = *slots[s];
      const float* w = &poses[s * kernels::kTrackPoseWords];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
          next.pose.rotation(i, j) = w[3 * i + j];
        next.pose.translation[i] = w[9 + i];
      }
      const bool finite = next.pose.rotation.allFinite() && next.pose.translation.allFinite();
      refined.push_back(
          {next, tracker::assess_track(std::span<const float>(&sums[s * kernels::kTrackSumWords],
                                                              kernels::kTrackSumWords),
                                       finite, options.min_confidence, options.min_view_fraction)});
    }
    // A challenger that the depth supports better takes its track's place (a fresh track).
    for (size_t c = 0; c < challengers.size(); ++c) {
      Refined& mine = refined[tracks.size() + c];
      Refined& theirs = refined[challengers[c].against];
      if (better(mine.a, theirs.a)) {
        theirs = mine;
        tracks[challengers[c].against] = challengers[c].track;
      }
    }
    challengers.clear();
    std::vector<Track> kept;
    for (size_t s = 0; s < tracks.size(); ++s) {
      Track next = refined[s].next;
      const tracker::TrackAssessment& a = refined[s].a;
      if (a.loss != TrackLoss::kNone) {
        r.objects.push_back(report(tracks[s], a));  // the last good pose, marked lost
        lost.push_back(classes[next.pose.class_id] + " (" + track_loss_name(a.loss) + ")");
        continue;
      }
      ++next.frames;
      r.objects.push_back(report(next, a));
      kept.push_back(next);
    }
    tracks = std::move(kept);
  }
};

Tracker::Tracker(const ModelSummary& model, const TrackerOptions& options, const Device& device)
    : impl_(std::make_unique<Impl>(model, options, context_of(device))) {}
Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

void Tracker::seed(const FrameResult& detection, SeedMode mode) {
  impl_->seed(detection, mode);
}

TrackResult Tracker::track(const DepthImage& depth, const CameraIntrinsics& k, float depth_scale) {
  return impl_->track(depth, k, depth_scale);
}

bool Tracker::needs_detection() const {
  return impl_->needs;
}

int Tracker::tracked_objects() const {
  return static_cast<int>(impl_->tracks.size());
}

std::string Tracker::device_name() const {
  return impl_->ctx->info().name;
}

}  // namespace pvn3d
