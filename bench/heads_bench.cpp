// pvn3d-bench-points modes heads (the three heads on the full configuration) and branch (the
// full point branch), with a per-node table from the GPU timestamps.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <random>

#include "bench/bench_points.h"
#include "bench/scene_cloud.h"
#include "host/point_branch.h"
#include "runtime/context.h"

namespace pvn3d::bench {

namespace {

std::vector<float> uniform(size_t n, uint32_t seed, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (float& x : v)
    x = d(rng);
  return v;
}

// One head at one point, straight from the weight store (BatchNorm as BatchNorm), in double.
std::vector<double> head_at(const WeightStore& w, const std::string& name,
                            const std::vector<int>& hidden, int64_t out_channels,
                            std::vector<double> x) {
  for (size_t l = 0; l <= hidden.size(); ++l) {
    const std::string p = name + "." + std::to_string(l);
    const bool last = l == hidden.size();
    const int64_t in = static_cast<int64_t>(x.size()), out = last ? out_channels : hidden[l];
    const auto wt = w.values(p + ".conv.weight", {out, in, 1});
    std::vector<double> y(static_cast<size_t>(out));
    for (int64_t o = 0; o < out; ++o) {
      double s = 0;
      for (int64_t i = 0; i < in; ++i)
        s += static_cast<double>(wt[o * in + i]) * x[i];
      if (last) {
        s += w.values(p + ".conv.bias", {out})[o];
      } else {
        const std::string bn = p + ".normlayer.bn";
        const double scale =
            w.values(bn + ".weight", {out})[o] /
            std::sqrt(static_cast<double>(w.values(bn + ".running_var", {out})[o]) + 1e-5);
        s = (s - w.values(bn + ".running_mean", {out})[o]) * scale +
            w.values(bn + ".bias", {out})[o];
        s = std::max(s, 0.0);
      }
      y[o] = s;
    }
    x = std::move(y);
  }
  return x;
}

// Prints the nodes of the last run, one line each, and the total.
void print_profile(const Plan& plan) {
  std::printf("| node | op | ms | GFLOP/s |\n|---|---|---|---|\n");
  double total = 0;
  for (const NodeProfile& p : plan.profile()) {
    total += p.ms;
    if (p.flops > 0)
      std::printf("| %s | %s | %.2f | %.1f |\n", p.name.c_str(), p.type.c_str(), p.ms,
                  p.flops / p.ms / 1e6);
    else
      std::printf("| %s | %s | %.2f | |\n", p.name.c_str(), p.type.c_str(), p.ms);
  }
  std::printf("total    %.1f ms GPU\n", total);
}

}  // namespace

int bench_heads(const Args& a) {
  Context ctx;
  NetworkConfig config = a.tiny ? NetworkConfig::tiny() : NetworkConfig::full();
  config.num_points = static_cast<int>(a.n);
  const WeightStore weights = random_weights(config, 1);
  const int64_t n = a.n;
  const int64_t per_point = config.fused_channels() - config.fusion.conv4;
  const int64_t global = config.fusion.conv4;
  // Post-ReLU-like features.
  const std::vector<float> pp = uniform(static_cast<size_t>(per_point * n), 1, 0.0f, 2.0f);
  const std::vector<float> gl = uniform(static_cast<size_t>(global), 2, 0.0f, 2.0f);

  Graph g;
  FusionOutput fusion;
  fusion.mode = a.global;
  std::vector<float> fused;
  if (a.global == GlobalFeature::kBroadcast) {
    fused = pp;
    for (int64_t c = 0; c < global; ++c)
      fused.insert(fused.end(), static_cast<size_t>(n), gl[c]);
    fusion.fused = g.input("fused", f32({per_point + global, n}));
  } else {
    fusion.per_point = g.input("per_point", f32({per_point, n}));
    fusion.global = g.input("global", f32({global, 1}));
  }
  const Heads heads = add_heads(g, config, weights, fusion);
  g.output("seg", heads.seg);
  g.output("kp", heads.kp);
  g.output("ctr", heads.ctr);
  Plan plan(ctx, std::move(g), {.profile = true});
  if (a.global == GlobalFeature::kBroadcast) {
    plan.set_input("fused", fused);
  } else {
    plan.set_input("per_point", pp);
    plan.set_input("global", gl);
  }
  const Timing t = time_plan(plan, a);

  // Check 8 sampled points of every head.
  const std::vector<float> out[] = {plan.output("seg"), plan.output("kp"), plan.output("ctr")};
  const std::string names[] = {"SEG_layer", "KpOF_layer", "CtrOf_layer"};
  const std::vector<int>* hidden[] = {&config.heads.seg, &config.heads.kp, &config.heads.ctr};
  const int64_t channels[] = {config.num_classes, 3 * int64_t{config.num_keypoints}, 3};
  double worst = 0;
  for (int s = 0; s < 8; ++s) {
    const int64_t j = (s * 7919) % n;
    std::vector<double> x(static_cast<size_t>(per_point + global));
    for (int64_t c = 0; c < per_point; ++c)
      x[c] = pp[c * n + j];
    for (int64_t c = 0; c < global; ++c)
      x[per_point + c] = gl[c];
    for (int h = 0; h < 3; ++h) {
      const auto want = head_at(weights, names[h], *hidden[h], channels[h], x);
      for (int64_t c = 0; c < channels[h]; ++c) {
        const double got = out[h][c * n + j];
        const double err = std::fabs(got - want[c]) / std::max(1.0, std::fabs(want[c]));
        worst = std::max(worst, std::isnan(got) ? INFINITY : err);
      }
    }
  }
  if (!(worst <= 1e-3)) {
    std::cerr << "pvn3d-bench-points: heads result is wrong (relative error " << worst << ")\n";
    return 1;
  }
  print_device(ctx);
  std::printf("heads    full configuration, N=%lld, global feature %s\n", static_cast<long long>(n),
              a.global == GlobalFeature::kBroadcast ? "broadcast (1792-channel input)"
                                                    : "folded into a per-frame bias");
  print_profile(plan);
  print_timing(t, a.reps);
  std::printf("check    8 sampled points of every head, max relative error %.2e\n", worst);
  return 0;
}

int bench_branch(const Args& a) {
  Context ctx;
  NetworkConfig config = a.tiny ? NetworkConfig::tiny() : NetworkConfig::full();
  config.num_points = static_cast<int>(a.n);
  const WeightStore weights = random_weights(config, 1);
  const int64_t n = a.n;
  std::vector<float> cloud = scene_cloud(n);
  const std::vector<float> colours = uniform(static_cast<size_t>(3 * n), 3, 0.0f, 255.0f);
  const std::vector<float> normals = uniform(static_cast<size_t>(3 * n), 4, -0.577f, 0.577f);
  cloud.insert(cloud.end(), colours.begin(), colours.end());
  cloud.insert(cloud.end(), normals.begin(), normals.end());

  Graph g;
  const PointBranch branch =
      add_point_branch(g, config, weights, g.input("cloud", f32({9, n})), {}, {a.fps});
  g.output("features", branch.features);
  g.output("fps0", branch.fps_idx[0]);
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("cloud", cloud);
  const Timing t = time_plan(plan, a);

  std::vector<int32_t> idx(static_cast<size_t>(config.pointnet.sa[0].npoint));
  plan.read_output("fps0", idx);
  const std::vector<float> xyz(cloud.begin(), cloud.begin() + 3 * n);
  if (idx != kernels::furthest_point_sample_reference(xyz, n, config.pointnet.sa[0].npoint).idx) {
    std::cerr << "pvn3d-bench-points: SA1's FPS differs from the CPU reference\n";
    return 1;
  }
  for (float v : plan.output("features"))
    if (!std::isfinite(v)) {
      std::cerr << "pvn3d-bench-points: the point features hold a non-finite value\n";
      return 1;
    }
  print_device(ctx);
  std::printf("branch   %s configuration, N=%lld\n", config.name.c_str(),
              static_cast<long long>(n));
  std::map<std::string, double> by_type;
  for (const NodeProfile& p : plan.profile())
    by_type[p.type.rfind("gemm", 0) == 0 ? "gemm" : p.type] += p.ms;
  std::printf("| op | ms (last run) |\n|---|---|\n");
  for (const auto& [type, ms] : by_type)
    std::printf("| %s | %.1f |\n", type.c_str(), ms);
  print_timing(t, a.reps);
  std::printf("check    SA1 FPS indices identical to the CPU reference, features finite\n");
  return 0;
}

}  // namespace pvn3d::bench
