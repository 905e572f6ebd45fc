// pvn3d-bench-track: the tracker (include/pvn3d/tracker.h) frame by frame on a rendered video
// sequence of `pvn3d synth`'s objects (host/synth/sequence.h).
//
//   pvn3d-bench-track [--size 640x480] [--objects 5] [--frames 300] [--rendered 30]
//                     [--iterations 6] [--seed 1] [--device D] [--back-face-culling]
//       speed: seeded with the ground truth of the first frame, the tracker runs --frames frames,
//       cycling forth and back over --rendered rendered ones (so the motion stays smooth); prints
//       the per-frame time (track(), its device part and upload), FPS, losses and the tracked
//       poses' error against the ground truth.
//   pvn3d-bench-track --recovery --model M [--occlusion-frames 10] [--redetect-every 5] [--seed 1]
//       recovery: at the model's size, a sequence where a board hides an object completely for
//       --occlusion-frames frames; the model detects whenever the tracker asks. Prints, per frame,
//       the hidden object's state and error, then when it was lost and when it was tracked again
//       (translation within 2 cm of the truth).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <numeric>

#include "bench/bench_util.h"
#include "host/cli/cli_options.h"
#include "host/synth/camera.h"
#include "host/synth/frame_renderer.h"
#include "host/synth/objects.h"
#include "host/synth/scene_sampler.h"
#include "host/synth/sequence.h"
#include "pvn3d/pose_estimator.h"
#include "pvn3d/tracker.h"
#include "runtime/context.h"

namespace {

using namespace pvn3d;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

struct Sequence {
  synth::PinholeCamera camera;
  std::vector<synth::SynthObject> objects;
  std::vector<synth::RenderedFrame> frames;
};

Sequence render_sequence(int width, int height, int objects, int frames, uint64_t seed,
                         const synth::SequenceOptions& motion) {
  Sequence s;
  s.camera = synth::ycb_k1_camera(width, height);
  s.objects = synth::resolve_objects("default", {});
  synth::SceneOptions scene;
  scene.min_objects = scene.max_objects = objects;
  synth::Rng layout(seed, 0);
  const synth::SceneSample base = synth::sample_scene(s.objects, s.camera, scene, layout);
  synth::RenderOptions render;
  render.full_masks = false;
  for (int f = 0; f < frames; ++f) {
    synth::Rng noise(seed, static_cast<uint64_t>(f) + 1);
    s.frames.push_back(synth::render_frame(
        s.objects, s.camera, synth::sequence_frame(base, s.objects, motion, f), render, noise));
  }
  return s;
}

ModelSummary summary_of(const Sequence& s) {
  ModelSummary m;
  m.config = "synth";
  m.width = s.camera.width;
  m.height = s.camera.height;
  m.classes = {"background"};
  for (const auto& o : s.objects)
    m.classes.push_back(o.name);
  return m;
}

TrackerOptions tracker_options(const Sequence& s, int iterations, bool culling) {
  TrackerOptions o;
  o.iterations = iterations;
  // Without normals every model point counts, about half of them facing away: half the
  // confidence of a fully visible object.
  if (!culling) o.min_confidence = 0.15f;
  o.width = s.camera.width;
  o.height = s.camera.height;
  o.model_points.assign(s.objects.size() + 1, {});
  o.model_normals.assign(s.objects.size() + 1, {});
  for (size_t c = 0; c < s.objects.size(); ++c) {
    const Mesh& m = s.objects[c].mesh;
    const size_t step = std::max<size_t>(1, (m.positions.size() + 1999) / 2000);
    for (size_t i = 0; i < m.positions.size(); i += step) {
      o.model_points[c + 1].push_back({m.positions[i].x(), m.positions[i].y(), m.positions[i].z()});
      if (culling)
        o.model_normals[c + 1].push_back({m.normals[i].x(), m.normals[i].y(), m.normals[i].z()});
    }
  }
  return o;
}

FrameResult truth_of(const Sequence& s, const synth::RenderedFrame& f) {
  FrameResult r;
  r.usable = true;
  for (const auto& g : f.gt) {
    ObjectPose o;
    o.class_id = g.object + 1;
    o.class_name = s.objects[g.object].name;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        o.rotation[i][j] = g.R_m2c(i, j);
      o.translation[i] = g.t_m2c[i];
    }
    r.objects.push_back(o);
  }
  return r;
}

double translation_error(const TrackedObject& o, const synth::RenderedFrame& f) {
  for (const auto& g : f.gt)
    if (g.object + 1 == o.class_id)
      return (Eigen::Vector3d(o.translation[0], o.translation[1], o.translation[2]) - g.t_m2c)
          .norm();
  return 1e9;
}

CameraIntrinsics intrinsics(const synth::PinholeCamera& c) {
  return {static_cast<float>(c.fx), static_cast<float>(c.fy), static_cast<float>(c.cx),
          static_cast<float>(c.cy)};
}

// 1 raw unit = 0.1 mm (RenderOptions::depth_scale_mm).
constexpr float kUnitsPerMetre = 10000.0f;

int speed(int width, int height, int objects, int frames, int rendered, int iterations,
          bool culling, uint64_t seed, const std::string& device) {
  synth::SequenceOptions motion;
  motion.occlusion_frames = 0;
  std::fprintf(stderr, "rendering %d frames %dx%d with %d objects...\n", rendered, width, height,
               objects);
  const Sequence s = render_sequence(width, height, objects, rendered, seed, motion);
  auto ctx = open_device(device);
  Tracker tracker(summary_of(s), tracker_options(s, iterations, culling), ctx);
  tracker.seed(truth_of(s, s.frames[0]));
  std::vector<double> total, device_ms, upload;
  std::vector<double> errors;
  std::map<std::string, std::vector<double>> class_errors;
  std::map<std::string, int> class_losses;
  int losses = 0;
  const CameraIntrinsics k = intrinsics(s.camera);
  const int warmup = 3;
  for (int i = 0; i < frames + warmup; ++i) {
    const int period = 2 * (rendered - 1);
    const int phase = period > 0 ? i % period : 0;
    const synth::RenderedFrame& f = s.frames[phase < rendered ? phase : period - phase];
    const TrackResult r =
        tracker.track({f.depth.width, f.depth.height, f.depth.data}, k, kUnitsPerMetre);
    for (const TrackedObject& o : r.objects) {
      if (o.lost) {
        ++losses;
        ++class_losses[o.class_name];
        continue;
      }
      if (i >= warmup) errors.push_back(translation_error(o, f));
      if (i >= warmup) class_errors[o.class_name].push_back(translation_error(o, f));
    }
    if (r.needs_detection) tracker.seed(truth_of(s, f));  // an oracle detector
    if (i < warmup) continue;
    total.push_back(r.times.total_ms);
    device_ms.push_back(r.times.device_ms);
    upload.push_back(r.times.upload_ms);
  }
  std::printf("device: %s\n", tracker.device_name().c_str());
  std::printf("tracker: %dx%d, %d objects, %d ICP iterations, %d frames (after %d warm-up)\n",
              width, height, objects, iterations, frames, warmup);
  std::printf("per frame: %.2f ms median, %.2f ms mean, %.2f ms p95 -> %.0f FPS (median)\n",
              bench::median(total), mean(total), percentile(total, 0.95),
              1000.0 / bench::median(total));
  std::printf("  device %.2f ms median, upload %.2f ms median\n", bench::median(device_ms),
              bench::median(upload));
  std::printf("tracked poses: translation error %.2f mm median, %.2f mm p95; %d losses\n",
              1000 * bench::median(errors), 1000 * percentile(errors, 0.95), losses);
  for (const auto& [name, e] : class_errors)
    std::printf("  %-10s %.2f mm median, %.2f mm p95, %d losses\n", name.c_str(),
                1000 * bench::median(e), 1000 * percentile(e, 0.95), class_losses[name]);
  return 0;
}

int recovery(const std::string& model, int hold, int redetect_every, bool culling, uint64_t seed,
             const std::string& device) {
  auto ctx = open_device(device);
  PoseEstimator estimator(model, {}, ctx);
  const ModelSummary& m = estimator.model();
  synth::SequenceOptions motion;
  motion.occlusion_frames = hold;
  motion.occlusion_start = 10;
  const int frames = motion.occlusion_start + 2 * motion.occlusion_ramp + hold + 20;
  std::fprintf(stderr, "rendering %d frames %dx%d...\n", frames, m.width, m.height);
  const Sequence s = render_sequence(m.width, m.height, 4, frames, seed, motion);
  TrackerOptions o = tracker_options(s, 6, culling);
  // A lost object comes back only with a detection: after a loss the tracker asks for one at
  // once, but if the object is still hidden then, only the periodic detection finds it again.
  o.redetect_every = redetect_every;
  Tracker tracker(m, o, ctx);
  const CameraIntrinsics k = intrinsics(s.camera);
  const int hidden_class = s.frames[0].gt.at(0).object + 1;
  int detections = 0, lost_at = -1, back_at = -1, last_hidden = -1;
  for (int i = 0; i < frames; ++i) {
    const synth::RenderedFrame& f = s.frames[i];
    const DepthImage depth{f.depth.width, f.depth.height, f.depth.data};
    if (tracker.needs_detection()) {
      tracker.seed(
          estimator.estimate({f.rgb.width, f.rgb.height, f.rgb.data}, depth, k, kUnitsPerMetre));
      ++detections;
    }
    const TrackResult r = tracker.track(depth, k, kUnitsPerMetre);
    const bool hidden = synth::sequence_fully_occluded(motion, i);
    if (hidden) last_hidden = i;
    const TrackedObject* t = nullptr;
    for (const auto& x : r.objects)
      if (x.class_id == hidden_class) t = &x;
    const double err = t ? translation_error(*t, f) : -1;
    std::printf("frame %3d %s: %s", i, hidden ? "hidden " : "visible",
                !t        ? "not tracked"
                : t->lost ? "lost"
                          : "tracked");
    if (t)
      std::printf(" (%s, confidence %.2f, error %.1f mm)", track_loss_name(t->loss), t->confidence,
                  1000 * err);
    std::printf("\n");
    if (t && t->lost && lost_at < 0) lost_at = i;
    if (last_hidden >= 0 && !hidden && back_at < 0 && t && !t->lost && err < 0.02) back_at = i;
  }
  std::printf("device: %s\n", tracker.device_name().c_str());
  std::printf(
      "recovery: %s hidden in frames %d..%d; lost at frame %d; tracked within 2 cm again at frame "
      "%d (%d frames after the last hidden one); %d detections in %d frames\n",
      m.classes.at(hidden_class).c_str(), last_hidden - hold + 1, last_hidden, lost_at, back_at,
      back_at >= 0 ? back_at - last_hidden : -1, detections, frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    CLI::App app{"the tracker frame by frame on a rendered video sequence", "pvn3d-bench-track"};
    cli::configure_app(app, "exit status: 0 done; 1 an error; 2 a bad option");
    std::string size = "640x480", device, model;
    long long objects = 5, frames = 300, rendered = 30, iterations = 6, seed = 1, hold = 10,
              redetect_every = 5;
    bool recovery_mode = false, culling = false;
    app.add_option("--size", size, "WxH (640x480)")->check(cli::image_size());
    app.add_option("--objects", objects, "objects in the scene (5)")
        ->transform(cli::integer_in(1, 5));
    app.add_option("--frames", frames, "timed frames (300)")->transform(cli::integer_in(1, 100000));
    app.add_option("--rendered", rendered, "distinct rendered frames (30)")
        ->transform(cli::integer_in(1, 1000));
    app.add_option("--iterations", iterations, "ICP iterations (6)")
        ->transform(cli::integer_in(1, 50));
    app.add_option("--seed", seed, "scene seed (1)")->transform(cli::integer_in(0, 1LL << 40));
    app.add_option("--device", device, "device index or name substring");
    app.add_flag("--back-face-culling", culling, "give the tracker the meshes' normals");
    app.add_flag("--recovery", recovery_mode, "the occlusion and recovery run (needs --model)");
    app.add_option("--model", model, "the detector for --recovery");
    app.add_option("--occlusion-frames", hold, "frames fully hidden (10)")
        ->transform(cli::integer_in(1, 1000));
    app.add_option("--redetect-every", redetect_every, "with --recovery: detect every K frames (5)")
        ->transform(cli::integer_in(0, 1000));
    if (const auto status = cli::parse_command_line(app, argc, argv)) return *status;
    if (recovery_mode) {
      if (model.empty()) throw cli::UsageError("--recovery", "needs --model M");
      return recovery(model, static_cast<int>(hold), static_cast<int>(redetect_every), culling,
                      static_cast<uint64_t>(seed), device);
    }
    const auto x = size.find('x');
    return speed(std::stoi(size.substr(0, x)), std::stoi(size.substr(x + 1)),
                 static_cast<int>(objects), static_cast<int>(frames), static_cast<int>(rendered),
                 static_cast<int>(iterations), culling, static_cast<uint64_t>(seed), device);
  } catch (const std::exception& e) {
    std::cerr << "pvn3d-bench-track: " << e.what() << "\n";
    return 1;
  }
}
