// pvn3d-bench-pose: times the pre- and post-processing ops on the device with GPU timestamps.
//
//   pvn3d-bench-pose mean_shift [--n 12288] [--groups 1] [--batches 1] [--iterations 300]
//                               [--workgroups 0] [--reps 3] [--warmup 1]
//   pvn3d-bench-pose post [--n 12288] [--objects 6] [--classes 22] [--multi] [--min-votes 0]
//                         [--linemod] [--densest] [--reps 3]
//   pvn3d-bench-pose pre [--height 480] [--width 640] [--n 12288] [--sampled]
//                        [--scene plane|synth|real] [--reps 3]
//   pvn3d-bench-pose MODE --help: the mode's options
//
// post: the whole PostProcessor on synthetic head outputs (objects of ~1000-1500 points, the
// rest background, 5 mm noise and 10 % outlier votes); poses are checked against the truth.
// pre: the whole Preprocessor on a depth image: `plane` (default) a tilted plane, a sphere and a
// box within 3 m (tests/support/depth_scene.h), `synth` the five objects of `pvn3d synth` on a
// table (bench/synthetic_frame.h, the frame pvn3d-bench runs), `real` a real-scale frame with
// range to 5 m, depth edges, holes, isolated fragments and flying pixels
// (tests/support/real_depth_scene.h); every normal search must finish. Both print the time of
// every node and the process's CPU time per run.
//
// mean_shift: N slots split evenly into `groups` problems of PVN3D-like centre votes (a Gaussian
// cluster, sigma 1 cm, plus 10 % outliers in a 0.5 m cube) in each of `batches` batches. The
// modes are checked against the cluster centres (within 5 mm) before any number is printed.
#include <sys/resource.h>
#include <algorithm>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "bench/synthetic_frame.h"
#include "host/cli/cli_options.h"
#include "host/estimator/instance_votes.h"
#include "host/pose/post_processor.h"
#include "host/preprocess/preprocessor.h"
#include "kernels/mean_shift.h"
#include "runtime/context.h"
#include "runtime/plan.h"
#include "tests/support/depth_scene.h"
#include "tests/support/pose_scene.h"
#include "tests/support/real_depth_scene.h"

namespace {

using namespace pvn3d;

struct Args {
  std::string op;
  int64_t n = 12288, groups = 1, batches = 1;
  int iterations = 300, reps = 3, warmup = 1;
  uint32_t workgroups = 0;
  int objects = 6, classes = 22, height = 480, width = 640;
  bool multi = false, linemod = false, sampled = false, densest = false;
  long long min_votes = 0;
  std::string scene = "plane";
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

int bench_mean_shift(const Args& a) {
  Context ctx;
  std::mt19937 rng(1);
  std::normal_distribution<float> normal(0.0f, 0.01f);
  std::uniform_real_distribution<float> u(-0.25f, 0.25f);
  std::vector<float> votes(a.batches * a.n * 4, 0.0f);
  std::vector<int32_t> offsets(a.groups + 1), slot_group(a.n);
  std::vector<float> centres(a.batches * a.groups * 3);
  for (int64_t g = 0; g <= a.groups; ++g)
    offsets[g] = static_cast<int32_t>(g * a.n / a.groups);
  for (int64_t b = 0; b < a.batches; ++b) {
    for (int64_t g = 0; g < a.groups; ++g) {
      float* c = &centres[(b * a.groups + g) * 3];
      c[0] = u(rng);
      c[1] = u(rng);
      c[2] = 1.0f + u(rng);
      for (int32_t s = offsets[g]; s < offsets[g + 1]; ++s) {
        slot_group[s] = static_cast<int32_t>(g);
        float* v = &votes[(b * a.n + s) * 4];
        const bool outlier = (s * 7919) % 10 == 0;
        for (int d = 0; d < 3; ++d)
          v[d] = c[d] + (outlier ? u(rng) : normal(rng));
        v[3] = 1.0f;
      }
    }
  }

  kernels::MeanShiftOptions opt;
  opt.max_iterations = a.iterations;
  opt.max_workgroups = a.workgroups;
  Graph g;
  auto ms = kernels::add_mean_shift(g, "mean_shift", g.input("votes", f32({a.batches, a.n, 4})),
                                    g.input("offsets", i32({a.groups + 1})),
                                    g.input("slot_group", i32({a.n})), opt);
  g.output("modes", ms.modes);
  g.output("state", ms.state);
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("votes", votes);
  plan.set_input("offsets", offsets);
  plan.set_input("slot_group", slot_group);

  const bench::RunTimes times = bench::time_first_node(plan, a.warmup, a.reps);
  const std::vector<double>& gpu_ms = times.gpu_ms;
  const std::vector<double>& wall_ms = times.wall_ms;

  const std::vector<float> modes = plan.output("modes");
  std::vector<int32_t> state(a.batches * a.groups * kernels::kMeanShiftStateWords);
  plan.read_output("state", state);
  double worst = 0;
  int max_iter = 0;
  for (int64_t q = 0; q < a.batches * a.groups; ++q) {
    double d2 = 0;
    for (int d = 0; d < 3; ++d)
      d2 += std::pow(modes[q * 4 + d] - centres[q * 3 + d], 2);
    worst = std::max(worst, std::isnan(d2) ? INFINITY : std::sqrt(d2));
    max_iter = std::max(
        max_iter, state[q * kernels::kMeanShiftStateWords + kernels::kMeanShiftIterationsWord]);
  }
  if (!(worst <= 0.005)) {
    std::cerr << "pvn3d-bench-pose: a mode is " << worst * 1000 << " mm from its cluster\n";
    return 1;
  }
  std::printf("device     %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
  std::printf("mean_shift N=%lld groups=%lld batches=%lld, %zu dispatches recorded\n",
              static_cast<long long>(a.n), static_cast<long long>(a.groups),
              static_cast<long long>(a.batches), plan.dispatch_count());
  std::printf("iterations %d (most of any problem; at most %d recorded)\n", max_iter, a.iterations);
  std::printf("time       %.2f ms GPU (median of %d), %.2f ms wall, min GPU %.2f ms\n",
              median(gpu_ms), a.reps, median(wall_ms),
              *std::min_element(gpu_ms.begin(), gpu_ms.end()));
  std::printf("check      modes within %.2f mm of the cluster centres\n", worst * 1000);
  return 0;
}

// Runs `plan` warmup + reps times and prints the per-node GPU times (medians) and the total.
// User + system time of the whole process (every lavapipe thread): on a shared machine GPU
// timestamps on a CPU driver are wall-clock and grow with the load; this barely moves.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
         (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

void time_plan(Plan& plan, const Args& a) {
  std::vector<std::vector<double>> per_node;
  std::vector<double> total, wall, cpu;
  std::vector<NodeProfile> last;
  for (int r = 0; r < a.warmup + a.reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_ms();
    plan.run();
    const double c = process_cpu_ms() - c0;
    const double w =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (r < a.warmup) continue;
    cpu.push_back(c);
    last = plan.profile();
    per_node.resize(last.size());
    double sum = 0;
    for (size_t i = 0; i < last.size(); ++i) {
      per_node[i].push_back(last[i].ms);
      sum += last[i].ms;
    }
    total.push_back(sum);
    wall.push_back(w);
  }
  for (size_t i = 0; i < last.size(); ++i)
    std::printf("  %-34s %-18s %9.2f ms\n", last[i].name.c_str(), last[i].type.c_str(),
                median(per_node[i]));
  std::printf(
      "total      %.2f ms GPU (median of %d), %.2f ms wall, min GPU %.2f ms, CPU (all threads) "
      "%.2f ms median, %.2f ms min\n",
      median(total), a.reps, median(wall), *std::min_element(total.begin(), total.end()),
      median(cpu), *std::min_element(cpu.begin(), cpu.end()));
}

int bench_post(const Args& a) {
  if (a.objects > a.classes - 1)
    throw cli::UsageError("--objects", "must be less than --classes (one object per class)");
  Context ctx;
  const int keypoints = 8;
  std::vector<test::PlacedObject> objs;
  const int per_object = static_cast<int>(a.n * 2 / 3 / a.objects);
  for (int o = 0; o < a.objects; ++o) {
    const double x = -0.25 + 0.5 * o / std::max(1, a.objects - 1);
    objs.push_back({1 + o % (a.classes - 1),
                    test::make_pose(0.2 + o, 1, 0.3 * o, 20.0 + 25 * o, {x, 0.03 * (o % 3), 0.9}),
                    per_object});
  }
  int64_t used = 0;
  for (const auto& o : objs)
    used += o.points;
  const test::PoseScene s = test::make_pose_scene(
      a.classes, keypoints, objs, static_cast<int>(a.n - used), {0.005f, 0.1f, 0}, 1);
  NetworkConfig config = NetworkConfig::tiny(a.classes);
  config.num_points = static_cast<int>(a.n);
  config.num_keypoints = keypoints;
  const VotingSpec voting = a.linemod ? VotingSpec{0.08f, false, false} : VotingSpec{};
  pose::PostProcessOptions options;
  options.multi_instance = a.multi;
  options.min_votes = instance_vote_threshold(static_cast<int>(a.min_votes), static_cast<int>(a.n));
  if (a.densest) options.mean_shift_seeds = kernels::MeanShiftSeeds::kDensest;
  Graph g;
  pose::HeadTensors h{g.input("seg", f32({a.classes, a.n})),
                      g.input("kp", f32({3 * keypoints, a.n})), g.input("ctr", f32({3, a.n})),
                      g.input("xyz", f32({3, a.n}))};
  pose::PostProcessor post(config, s.objects, voting, options);
  post.build(g, h);
  // The mean-shift states, to report how many iterations each ran.
  std::vector<std::string> shifts;
  for (const char* node : {"pose.class_centres", "pose.instance_centres", "pose.keypoints"}) {
    if (auto id = g.find(std::string(node) + ":4")) {
      g.output(std::string(node) + ".state", *id);
      shifts.push_back(node);
    }
  }
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("seg", s.seg);
  plan.set_input("kp", s.kp);
  plan.set_input("ctr", s.ctr);
  plan.set_input("xyz", s.xyz);
  std::printf("device     %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
  std::printf("post       N=%lld, %d objects of %d points, %d classes, %s%s%s, %zu dispatches\n",
              static_cast<long long>(a.n), a.objects, per_object, a.classes,
              a.linemod ? "linemod" : "ycb", a.multi ? ", multi-instance" : "",
              a.densest ? ", densest seeds only" : "", plan.dispatch_count());
  time_plan(plan, a);
  for (const std::string& node : shifts) {
    std::vector<int32_t> state(plan.output_desc(node + ".state").shape.numel());
    plan.read_output(node + ".state", state);
    int most = 0;
    for (size_t q = 0; q < state.size() / kernels::kMeanShiftStateWords; ++q)
      most = std::max(most,
                      state[q * kernels::kMeanShiftStateWords + kernels::kMeanShiftIterationsWord]);
    std::printf("iterations %-24s at most %d\n", node.c_str(), most);
  }
  const auto poses = post.read(plan);
  double worst_mm = 0, worst_deg = 0;
  for (const auto& o : objs) {
    double best = 1e9, deg = 0;
    for (const auto& p : poses) {
      if (p.class_id != o.class_id) continue;
      const double mm = (p.pose.translation - o.pose.translation).norm() * 1000;
      if (mm < best) best = mm, deg = pose::rotation_error_deg(p.pose.rotation, o.pose.rotation);
    }
    worst_mm = std::max(worst_mm, best);
    worst_deg = std::max(worst_deg, deg);
  }
  if (!(worst_mm < 5 && worst_deg < 2)) {
    std::cerr << "pvn3d-bench-pose: poses are off (" << worst_mm << " mm, " << worst_deg
              << " deg)\n";
    return 1;
  }
  std::printf("check      %zu poses, worst %.2f mm, %.2f deg\n", poses.size(), worst_mm, worst_deg);
  return 0;
}

int bench_pre(const Args& a) {
  Context ctx;
  NetworkConfig config = NetworkConfig::tiny(4);
  config.height = a.height;
  config.width = a.width;
  config.num_points = static_cast<int>(a.n);
  InputSpec spec;
  spec.normals = a.sampled ? NormalsMode::kSampled : NormalsMode::kFullCloud;
  std::vector<uint16_t> depth;
  kernels::Intrinsics k;
  float depth_scale = 1000.0f;
  if (a.scene == "plane") {
    const test::DepthScene scene = test::make_depth_scene(a.height, a.width, 3);
    depth = scene.raw, k = scene.k, depth_scale = scene.depth_scale;
  } else if (a.scene == "real") {
    const test::RealDepthScene scene = test::make_real_depth_scene(a.height, a.width, 11);
    depth = scene.raw, k = scene.k, depth_scale = scene.depth_scale;
  } else {
    const bench::SyntheticFrame f = bench::render_synthetic_frame(a.width, a.height);
    depth = f.depth, k = {f.k.fx, f.k.fy, f.k.cx, f.k.cy}, depth_scale = f.units_per_metre;
  }
  std::vector<uint8_t> rgb(3 * a.height * a.width, 128);
  preprocess::Preprocessor pre(config, spec);
  Graph g;
  pre.build(g);
  Plan plan(ctx, std::move(g), {.profile = true});
  pre.initialize(plan);
  pre.set_frame(plan, rgb, depth, k, depth_scale);
  std::printf("device     %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
  std::printf("pre        %d x %d, N=%lld, normals on the %s, scene %s, %zu dispatches\n", a.height,
              a.width, static_cast<long long>(a.n), a.sampled ? "sampled points" : "full cloud",
              a.scene.c_str(), plan.dispatch_count());
  time_plan(plan, a);
  std::vector<int32_t> stats(4);
  plan.read_output("input.normal_stats", stats);
  const auto info = pre.read_info(plan);
  if (!info.usable) {
    std::cerr << "pvn3d-bench-pose: " << info.reason << "\n";
    return 1;
  }
  std::printf(
      "check      %d valid points; %d of %lld normals unfinished (must be 0); longest search %d "
      "iterations, %d searches resumed over %d search dispatches\n",
      info.valid_points, info.approximate_normals, static_cast<long long>(a.n), stats[1], stats[2],
      stats[3]);
  if (info.approximate_normals != 0) {
    std::cerr << "pvn3d-bench-pose: normals are wrong (searches unfinished)\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  constexpr const char* kFooter =
      "exit status: 0 done; 1 an error or a wrong result; 2 a bad option";
  CLI::App app{"times the pre- and post-processing on the device; every result is checked first",
               "pvn3d-bench-pose"};
  cli::configure_app(app, kFooter);
  app.require_subcommand(1);
  Args a;
  auto common = [&](CLI::App& m, const char* n_help) {
    cli::configure_app(m, kFooter);
    m.add_option("--n", a.n, n_help)->transform(cli::integer_in(1, 1 << 24));
    m.add_option("--reps", a.reps, "timed repetitions (3)")->transform(cli::integer_in(1, 100000));
    m.add_option("--warmup", a.warmup, "untimed runs first (1)")
        ->transform(cli::integer_in(0, 100000));
  };
  CLI::App* ms = app.add_subcommand("mean_shift", "mean-shift of PVN3D-like centre votes");
  common(*ms, "vote slots (12288)");
  ms->add_option("--groups", a.groups, "problems the slots are split into (1)")
      ->transform(cli::integer_in(1, 1 << 24));
  ms->add_option("--batches", a.batches, "batches of groups (1)")
      ->transform(cli::integer_in(1, 1024));
  ms->add_option("--iterations", a.iterations, "at most this many shifts (300)")
      ->transform(cli::integer_in(1, 100000));
  ms->add_option("--workgroups", a.workgroups, "workgroups (0: the op's choice)")
      ->transform(cli::integer_in(1, 1 << 16));
  CLI::App* post = app.add_subcommand("post", "the whole PostProcessor on synthetic head outputs");
  common(*post, "points (12288)");
  post->add_option("--objects", a.objects, "objects in the scene (6)")
      ->transform(cli::integer_in(1, 1000));
  post->add_option("--classes", a.classes, "classes with the background (22)")
      ->transform(cli::integer_in(2, 2048));
  post->add_flag("--multi", a.multi, "multi-instance voting");
  post->add_option("--min-votes", a.min_votes,
                   "with --multi: votes a cluster needs (0: 3 per 1024 points, as estimate)")
      ->transform(cli::integer_in(0, 1 << 20));
  post->add_flag("--linemod", a.linemod, "LineMOD's voting (no mask refinement)");
  post->add_flag("--densest", a.densest, "mean-shift moves only the densest seed");
  CLI::App* pre = app.add_subcommand("pre", "the whole Preprocessor on a synthetic depth image");
  common(*pre, "points sampled (12288)");
  pre->add_option("--height", a.height, "image height (480)")->transform(cli::integer_in(1, 16384));
  pre->add_option("--width", a.width, "image width (640)")->transform(cli::integer_in(1, 16384));
  pre->add_flag("--sampled", a.sampled, "normals on the sampled points (not the full cloud)");
  pre->add_option("--scene", a.scene,
                  "plane (a box within 3 m), synth (pvn3d synth's objects), real (a real-like "
                  "frame: depth edges, fragments, 2-5 m) (plane)")
      ->check(cli::one_of({"plane", "synth", "real"}));
  if (const auto status = cli::parse_command_line(app, argc, argv)) return *status;
  a.op = app.get_subcommands().front()->get_name();
  return cli::run_tool("pvn3d-bench-pose " + a.op, [&] {
    if (a.groups > a.n) throw cli::UsageError("--groups", "must not exceed --n");
    if (a.op == "post") return bench_post(a);
    if (a.op == "pre") return bench_pre(a);
    return bench_mean_shift(a);
  });
}
