// pvn3d-bench-points modes fps, ball_query and scaling, and the shared timing helpers.
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

#include "bench/bench_points.h"
#include "bench/scene_cloud.h"
#include "runtime/context.h"

namespace pvn3d::bench {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

std::vector<int32_t> read_i32(const Plan& plan, const std::string& name) {
  std::vector<int32_t> v(static_cast<size_t>(plan.output_desc(name).shape.numel()));
  plan.read_output(name, v);
  return v;
}

std::string scales_str(const std::vector<kernels::BallQueryScale>& scales) {
  std::string s;
  for (const auto& sc : scales)
    s += (s.empty() ? "" : ",") + std::to_string(sc.radius).substr(0, 6) + ":" +
         std::to_string(sc.nsample);
  return s;
}

struct FpsRun {
  Timing t;
  size_t dispatches = 0;
  bool ok = false;
};

FpsRun run_fps(Context& ctx, const Args& a, int64_t n, const std::vector<float>& xyz) {
  Graph g;
  kernels::FpsResult r =
      kernels::add_furthest_point_sample(g, "fps", g.input("xyz", f32({3, n})), a.npoint, a.fps);
  g.output("idx", r.idx);
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("xyz", xyz);
  FpsRun run;
  run.t = time_plan(plan, a);
  run.dispatches = plan.dispatch_count();
  run.ok = read_i32(plan, "idx") == kernels::furthest_point_sample_reference(xyz, n, a.npoint).idx;
  return run;
}

struct BallRun {
  Timing t;
  bool ok = false;
};

BallRun run_ball_query(Context& ctx, const Args& a, int64_t n, const std::vector<float>& xyz) {
  const std::vector<float> centres =
      kernels::furthest_point_sample_reference(xyz, n, a.npoint).centres;
  Graph g;
  TensorId x = g.input("xyz", f32({3, n}));
  TensorId c = g.input("centres", f32({3, a.npoint}));
  if (a.separate) {
    for (size_t s = 0; s < a.scales.size(); ++s)
      g.output("idx" + std::to_string(s),
               kernels::add_ball_query(g, "ball" + std::to_string(s), x, c, {a.scales[s]}, a.ball));
  } else {
    g.output("idx", kernels::add_ball_query(g, "ball", x, c, a.scales, a.ball));
  }
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("xyz", xyz);
  plan.set_input("centres", centres);
  BallRun run;
  run.t = time_plan(plan, a);
  run.ok = true;
  if (a.separate) {
    for (size_t s = 0; s < a.scales.size(); ++s) {
      const kernels::BallQueryScale one[] = {a.scales[s]};
      run.ok = run.ok && read_i32(plan, "idx" + std::to_string(s)) ==
                             kernels::ball_query_reference(xyz, n, centres, a.npoint, one);
    }
  } else {
    run.ok =
        read_i32(plan, "idx") == kernels::ball_query_reference(xyz, n, centres, a.npoint, a.scales);
  }
  return run;
}

double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto ms = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec / 1e3; };
  return ms(u.ru_utime) + ms(u.ru_stime);
}

}  // namespace

Timing time_plan(Plan& plan, const Args& a) {
  std::vector<double> ms, cpu;
  for (int r = 0; r < a.warmup + a.reps; ++r) {
    const double c0 = process_cpu_ms();
    plan.run();
    const double c1 = process_cpu_ms();
    if (r < a.warmup) continue;
    ms.push_back(profiled_ms(plan, ""));
    cpu.push_back(c1 - c0);
  }
  return {median(ms), *std::min_element(ms.begin(), ms.end()), median(cpu),
          *std::min_element(cpu.begin(), cpu.end())};
}

void print_timing(const Timing& t, int reps) {
  std::printf("time     %.2f ms GPU (median of %d), min %.2f ms\n", t.median_ms, reps, t.min_ms);
  std::printf("cpu      %.2f ms CPU per run (median), min %.2f ms\n", t.cpu_median_ms,
              t.cpu_min_ms);
}

double profiled_ms(const Plan& plan, const std::string& prefix) {
  double total = 0;
  for (const NodeProfile& p : plan.profile())
    if (p.name.rfind(prefix, 0) == 0) total += p.ms;
  return total;
}

void print_device(const Context& ctx) {
  std::printf("device   %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
}

int bench_fps(const Args& a) {
  Context ctx;
  const FpsRun run = run_fps(ctx, a, a.n, scene_cloud(a.n));
  if (!run.ok) {
    std::cerr << "pvn3d-bench-points: fps indices differ from the CPU reference\n";
    return 1;
  }
  print_device(ctx);
  std::printf("fps      N=%lld npoint=%lld variant %s local %u groups %u, %zu dispatches\n",
              static_cast<long long>(a.n), static_cast<long long>(a.npoint),
              kernels::fps_variant_name(a.fps.variant), a.fps.local, a.fps.groups, run.dispatches);
  print_timing(run.t, a.reps);
  std::printf("check    indices identical to the CPU reference\n");
  return 0;
}

int bench_ball_query(const Args& a) {
  Context ctx;
  const BallRun run = run_ball_query(ctx, a, a.n, scene_cloud(a.n));
  if (!run.ok) {
    std::cerr << "pvn3d-bench-points: ball_query indices differ from the CPU reference\n";
    return 1;
  }
  print_device(ctx);
  std::printf("ball     N=%lld npoint=%lld scales %s, %s, variant %s\n",
              static_cast<long long>(a.n), static_cast<long long>(a.npoint),
              scales_str(a.scales).c_str(),
              a.separate ? "one scan per radius" : "one scan for all radii",
              kernels::ball_query_variant_name(a.ball));
  print_timing(run.t, a.reps);
  std::printf("check    indices identical to the CPU reference\n");
  return 0;
}

int bench_scaling(const Args& a) {
  Context ctx;
  print_device(ctx);
  std::printf("scaling  npoint=%lld, ball query scales %s (one scan), median of %d (min)\n",
              static_cast<long long>(a.npoint), scales_str(a.scales).c_str(), a.reps);
  std::printf(
      "| N | FPS ms GPU (min) | FPS ms CPU | FPS ns CPU per point and pick | ball query ms GPU "
      "(min) | ball query ms CPU |\n|---|---|---|---|---|---|\n");
  for (int64_t n : a.ns) {
    const std::vector<float> xyz = scene_cloud(n);
    const FpsRun fps = run_fps(ctx, a, n, xyz);
    const BallRun ball = run_ball_query(ctx, a, n, xyz);
    if (!fps.ok || !ball.ok) {
      std::cerr << "pvn3d-bench-points: N = " << n << ": indices differ from the CPU reference\n";
      return 1;
    }
    std::printf(
        "| %lld | %.1f (%.1f) | %.1f | %.2f | %.1f (%.1f) | %.1f |\n", static_cast<long long>(n),
        fps.t.median_ms, fps.t.min_ms, fps.t.cpu_median_ms,
        fps.t.cpu_median_ms * 1e6 / (static_cast<double>(n) * static_cast<double>(a.npoint)),
        ball.t.median_ms, ball.t.min_ms, ball.t.cpu_median_ms);
  }
  std::printf("check    indices identical to the CPU reference at every N\n");
  return 0;
}

}  // namespace pvn3d::bench
