// pvn3d-bench-rgb: the whole RGB branch (host/rgb_branch.h) at a configuration's image size, as
// PVN3D runs it (build_rgb_branch_at_points: `final` on the N sampled pixels), with random
// weights and a random 0..255 image, timed with per-node GPU timestamps. Prints one row per
// convolution (its nodes summed: transforms and GEMMs for Winograd) with the effective GFLOP/s
// (the direct convolution's FLOPs over that time), then the other ops and the total. Per node the
// time is the minimum over the repetitions (on a shared machine noise only ever adds time); the
// total is given for the median and the best repetition.
//
//   pvn3d-bench-rgb [--config full|tiny] [--reps 3] [--warmup 1] [--points N]
//                   [--conv auto|direct|winograd2|winograd4] [--variant auto|texel|tiled]
//                   [--gemm auto|texel|tiled] [--json]     (--help: the options)
//
// --conv is applied to every convolution that algorithm can compute (as PVN3D_CONV is).
// Correctness is the tests' job (tests/conformance/rgb_branch_test.cpp); here the outputs are only
// checked to be finite.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <random>
#include <string>

#include "bench/bench_util.h"
#include "host/cli/cli_options.h"
#include "host/rgb_branch.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace {

using namespace pvn3d;

struct Args {
  std::string config = "full";
  int reps = 3, warmup = 1;
  int64_t points = 0;  // 0: the configuration's
  std::string conv;
  std::string variant_name = "auto", gemm_name = "auto";
  kernels::Conv2dVariant variant = kernels::Conv2dVariant::kAuto;
  kernels::GemmVariant gemm = kernels::GemmVariant::kAuto;
  bool json = false;
};

bool belongs(const std::string& node, const std::string& layer) {
  return node == layer || node.rfind(layer + "/", 0) == 0;
}

int run(const Args& a) {
  const NetworkConfig config = a.config == "full" ? NetworkConfig::full() : NetworkConfig::tiny();
  const int64_t h = config.height, w = config.width;
  const int64_t n = a.points ? a.points : config.num_points;
  if (n > h * w) throw cli::UsageError("--points", "more points than pixels");

  const WeightStore weights = random_weights(config, 1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> colour(0.0f, 255.0f);
  std::vector<float> image(3 * h * w);
  for (float& v : image)
    v = colour(rng);
  std::vector<int32_t> choose(static_cast<size_t>(h * w));
  for (int64_t i = 0; i < h * w; ++i)
    choose[i] = static_cast<int32_t>(i);
  std::shuffle(choose.begin(), choose.end(), rng);
  choose.resize(static_cast<size_t>(n));
  std::sort(choose.begin(), choose.end());

  Context ctx;
  Graph g;
  std::vector<RgbConvLayer> layers;
  RgbBranchOptions options;
  options.conv.variant = a.variant;
  if (!a.conv.empty()) options.conv.prefer = kernels::parse_conv_algorithm(a.conv);
  options.conv.gemm = a.gemm;
  options.layers = &layers;
  TensorId y = build_rgb_branch_at_points(g, config, weights, g.input("image", f32({3, h, w})),
                                          g.input("choose", i32({n})), options);
  g.output("embedding", y);
  const size_t node_count = g.num_nodes();
  const auto t0 = std::chrono::steady_clock::now();
  Plan plan(ctx, std::move(g), {.profile = true});
  const double compile_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  plan.set_input("image", image);
  plan.set_input("choose", std::span<const int32_t>(choose));

  // Per node, the median over the repetitions.
  std::vector<std::vector<double>> node_ms;
  std::vector<NodeProfile> names;
  std::vector<double> wall_ms, total_ms;
  for (int r = 0; r < a.warmup + a.reps; ++r) {
    const auto s = std::chrono::steady_clock::now();
    plan.run();
    const double wall =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count();
    if (r < a.warmup) continue;
    const std::vector<NodeProfile> prof = plan.profile();
    if (node_ms.empty()) {
      node_ms.resize(prof.size());
      names = prof;
    }
    double total = 0;
    for (size_t i = 0; i < prof.size(); ++i) {
      node_ms[i].push_back(prof[i].ms);
      total += prof[i].ms;
    }
    total_ms.push_back(total);
    wall_ms.push_back(wall);
  }
  for (float v : plan.output("embedding"))
    if (!std::isfinite(v)) {
      std::cerr << "pvn3d-bench-rgb: the embedding holds a NaN or infinity\n";
      return 1;
    }

  std::vector<double> min_ms(node_ms.size());
  for (size_t i = 0; i < node_ms.size(); ++i)
    min_ms[i] = *std::min_element(node_ms[i].begin(), node_ms[i].end());
  std::vector<bool> claimed(node_ms.size(), false);

  std::printf("device   %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
  std::printf(
      "branch   config %s, image %lld x %lld, %lld points, %zu nodes, %zu dispatches, "
      "compiled in %.1f s\n",
      config.name.c_str(), static_cast<long long>(h), static_cast<long long>(w),
      static_cast<long long>(n), node_count, plan.dispatch_count(), compile_s);
  std::printf("memory   activations %.1f MiB (naive %.1f), constants %.1f MiB\n",
              plan.memory().planned_bytes / 1048576.0, plan.memory().naive_bytes / 1048576.0,
              plan.memory().constant_bytes / 1048576.0);
  std::printf("\n%-30s %-34s %-9s %-9s %9s %8s\n", "convolution", "shape", "out", "algorithm",
              "min ms", "GFLOP/s");
  double conv_ms = 0, conv_flop = 0;
  for (const RgbConvLayer& l : layers) {
    double ms = 0;
    for (size_t i = 0; i < names.size(); ++i)
      if (belongs(names[i].name, l.name)) {
        ms += min_ms[i];
        claimed[i] = true;
      }
    const double flop = l.params.direct_flops(l.out_h, l.out_w);
    conv_ms += ms;
    conv_flop += flop;
    const std::string out = std::to_string(l.out_h) + "x" + std::to_string(l.out_w);
    if (a.json)
      std::printf(
          "{\"layer\":\"%s\",\"shape\":\"%s\",\"out\":\"%s\",\"algorithm\":\"%s\","
          "\"ms\":%.3f,\"effective_gflops\":%.2f}\n",
          l.name.c_str(), l.params.str().c_str(), out.c_str(),
          kernels::conv_algorithm_name(l.algorithm), ms, flop / ms / 1e6);
    else
      std::printf("%-30s %-34s %-9s %-9s %9.2f %8.2f\n", l.name.c_str(), l.params.str().c_str(),
                  out.c_str(), kernels::conv_algorithm_name(l.algorithm), ms, flop / ms / 1e6);
  }
  std::printf("\n%-30s %-28s %9s\n", "other node", "type", "min ms");
  double other_ms = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    if (claimed[i]) continue;
    other_ms += min_ms[i];
    std::printf("%-30s %-28s %9.2f\n", names[i].name.c_str(), names[i].type.c_str(), min_ms[i]);
  }
  const double total = bench::median(total_ms);
  const double best = *std::min_element(total_ms.begin(), total_ms.end());
  std::printf(
      "\nconvolutions %.1f ms (%.1f effective GFLOP/s over %.1f GFLOP), other ops %.1f ms\n",
      conv_ms, conv_flop / conv_ms / 1e6, conv_flop / 1e9, other_ms);
  std::printf("total    %.1f ms GPU (median of %d; sum of nodes), best %.1f ms, %.1f ms wall\n",
              total, a.reps, best, bench::median(wall_ms));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"the whole RGB branch at a configuration's image size, one row per convolution",
               "pvn3d-bench-rgb"};
  cli::configure_app(app, "exit status: 0 done; 1 an error or a non-finite output; 2 a bad option");
  Args a;
  app.add_option("--config", a.config, "full or tiny (full)")->check(cli::one_of({"full", "tiny"}));
  app.add_option("--reps", a.reps, "timed repetitions (3)")->transform(cli::integer_in(1, 100000));
  app.add_option("--warmup", a.warmup, "untimed runs first (1)")
      ->transform(cli::integer_in(0, 100000));
  app.add_option("--points", a.points, "pixels `final` runs on (the configuration's)")
      ->transform(cli::integer_in(1, 1 << 24));
  app.add_option("--conv", a.conv, "sets PVN3D_CONV: auto, direct, winograd2 or winograd4")
      ->check(cli::accepted_by(kernels::parse_conv_algorithm));
  app.add_option("--variant", a.variant_name, "conv2d variant: auto, texel or tiled (auto)")
      ->check(cli::accepted_by(kernels::parse_conv2d_variant));
  app.add_option("--gemm", a.gemm_name, "GEMM variant: auto, texel or tiled (auto)")
      ->check(cli::accepted_by(kernels::parse_gemm_variant));
  app.add_flag("--json", a.json, "one JSON line per row instead of the text");
  if (const auto status = cli::parse_command_line(app, argc, argv)) return *status;
  a.variant = kernels::parse_conv2d_variant(a.variant_name);
  a.gemm = kernels::parse_gemm_variant(a.gemm_name);
  return cli::run_tool("pvn3d-bench-rgb", [&] { return run(a); });
}
