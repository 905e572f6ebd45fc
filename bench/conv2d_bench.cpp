// pvn3d-bench-ops conv2d: one convolution (by default layer3's 3x3 256 -> 256 at 60 x 80) built
// with add_conv2d, timed with per-node GPU timestamps. The time is the sum over the convolution's
// nodes (one for the direct and GEMM algorithms, transforms and GEMMs for Winograd); the rate is
// "effective": the direct convolution's FLOPs divided by that time, whatever the algorithm did.
// 256 sampled outputs are checked against a double-precision direct convolution first.
#include "bench/conv2d_bench.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <random>

#include "bench/bench_util.h"
#include "host/cli/cli_options.h"
#include "kernels/conv2d.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace pvn3d::bench {

namespace {

using kernels::Activation;

Activation parse_activation(const std::string& v) {
  if (v == "none") return Activation::kNone;
  if (v == "relu") return Activation::kRelu;
  if (v == "prelu") return Activation::kPrelu;
  throw std::invalid_argument("expected none, relu or prelu, got '" + v + "'");
}

}  // namespace

const char* const kConv2dSummary =
    "one convolution (default: layer3's 3x3 256 -> 256 at 60 x 80), checked, then timed";

void add_conv2d_options(CLI::App& app, Conv2dArgs& a) {
  const auto positive = cli::integer_in(1, 1 << 20);
  app.add_option("--cin", a.cin, "input channels (256)")->transform(positive);
  app.add_option("--cout", a.cout, "output channels (256)")->transform(positive);
  app.add_option("--h", a.h, "input height (60)")->transform(positive);
  app.add_option("--w", a.w, "input width (80)")->transform(positive);
  app.add_option("--k", a.k, "kernel size (3)")->transform(positive);
  app.add_option("--stride", a.stride, "stride (1)")->transform(positive);
  app.add_option("--pad", a.pad, "padding (1)")->transform(cli::integer_in(0, 1 << 20));
  app.add_option("--dilation", a.dilation, "dilation (1)")->transform(positive);
  app.add_option("--act", a.act, "none, relu or prelu (relu)")
      ->check(cli::accepted_by(parse_activation));
  app.add_flag("--residual", a.residual, "add a residual input before the activation");
  app.add_option("--algorithm", a.algorithm, "auto, direct, gemm, winograd2 or winograd4 (auto)")
      ->check(cli::accepted_by(kernels::parse_conv_algorithm));
  app.add_option("--variant", a.variant, "auto, texel or tiled (auto)")
      ->check(cli::accepted_by(kernels::parse_conv2d_variant));
  app.add_option("--gemm", a.gemm, "the GEMM variant of the gemm algorithm: auto, texel or tiled")
      ->check(cli::accepted_by(kernels::parse_gemm_variant));
  app.add_option("--reps", a.reps, "timed repetitions (5)")->transform(cli::integer_in(1, 100000));
  app.add_option("--warmup", a.warmup, "untimed runs first (1)")
      ->transform(cli::integer_in(0, 100000));
  app.add_flag("--nodes", a.nodes, "also the time of every node type");
  app.add_flag("--json", a.json, "one JSON line instead of the text");
}

int bench_conv2d(const Conv2dArgs& a) {
  kernels::Conv2dParams p =
      kernels::Conv2dParams::square(a.cin, a.cout, a.k, a.stride, a.pad, a.dilation);
  p.activation = parse_activation(a.act);
  p.residual = a.residual;
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError("--k, --stride, --pad, --dilation", e.what());
  }
  const int64_t ho = p.out_h(a.h), wo = p.out_w(a.w);
  if (ho <= 0 || wo <= 0) throw cli::UsageError("--h, --w", "the image is smaller than the kernel");
  kernels::Conv2dOptions options;
  options.algorithm = kernels::parse_conv_algorithm(a.algorithm);
  options.variant = kernels::parse_conv2d_variant(a.variant);
  options.gemm = kernels::parse_gemm_variant(a.gemm);

  std::mt19937 rng(1);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  std::vector<float> x(a.cin * a.h * a.w), w(a.cout * p.gemm_k()), b(a.cout);
  std::vector<float> r(a.residual ? a.cout * ho * wo : 0);
  for (float& v : x)
    v = dist(rng);
  for (float& v : w)
    v = dist(rng) / std::sqrt(static_cast<float>(p.gemm_k()));
  for (float& v : b)
    v = dist(rng);
  for (float& v : r)
    v = dist(rng);
  const std::vector<float> slope =
      p.activation == Activation::kPrelu ? std::vector<float>{0.2f} : std::vector<float>{};

  Context ctx;
  Graph g;
  TensorId xt = g.input("x", f32({a.cin, a.h, a.w}));
  TensorId rt = a.residual ? g.input("r", f32({a.cout, ho, wo})) : TensorId{};
  const kernels::ConvAlgorithm algorithm = kernels::choose_conv_algorithm(p, options);
  TensorId y = kernels::add_conv2d(g, "conv", xt, p, {w, b, slope}, rt, {}, options);
  g.output("y", y);
  const size_t node_count = g.num_nodes();
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("x", x);
  if (a.residual) plan.set_input("r", r);

  std::vector<double> gpu_ms, wall_ms;
  std::map<std::string, std::vector<double>> by_type;
  for (int rep = 0; rep < a.warmup + a.reps; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    plan.run();
    const double wall =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (rep < a.warmup) continue;
    wall_ms.push_back(wall);
    double total = 0;
    std::map<std::string, double> types;
    for (const NodeProfile& n : plan.profile()) {
      total += n.ms;
      types[n.type] += n.ms;
    }
    gpu_ms.push_back(total);
    for (const auto& [type, ms] : types)
      by_type[type].push_back(ms);
  }

  // Spot check against a double-precision direct convolution.
  const std::vector<float> out = plan.output("y");
  std::uniform_int_distribution<int64_t> pick_c(0, a.cout - 1), pick_y(0, ho - 1),
      pick_x(0, wo - 1);
  double worst = 0;
  for (int s = 0; s < 256; ++s) {
    const int64_t co = pick_c(rng), oy = pick_y(rng), ox = pick_x(rng);
    double ref = b[co];
    for (int64_t ci = 0; ci < a.cin; ++ci)
      for (int64_t ky = 0; ky < a.k; ++ky)
        for (int64_t kx = 0; kx < a.k; ++kx) {
          const int64_t iy = oy * a.stride - a.pad + ky * a.dilation;
          const int64_t ix = ox * a.stride - a.pad + kx * a.dilation;
          if (iy < 0 || iy >= a.h || ix < 0 || ix >= a.w) continue;
          ref += static_cast<double>(w[((co * a.cin + ci) * a.k + ky) * a.k + kx]) *
                 x[(ci * a.h + iy) * a.w + ix];
        }
    const size_t o = (co * ho + oy) * wo + ox;
    if (a.residual) ref += r[o];
    ref = kernels::apply_activation(p.activation, static_cast<float>(ref),
                                    slope.empty() ? 0 : slope[0]);
    const double err = std::fabs(out[o] - ref) / std::max(1.0, std::fabs(ref));
    worst = std::max(worst, std::isnan(out[o]) ? INFINITY : err);
  }
  if (!(worst <= 1e-3)) {
    std::cerr << "pvn3d-bench-ops: conv2d result is wrong (relative error " << worst << ")\n";
    return 1;
  }

  const double flop = p.direct_flops(ho, wo);
  const double gpu = median(gpu_ms), wall = median(wall_ms);
  const double best = *std::min_element(gpu_ms.begin(), gpu_ms.end());
  const char* algo = kernels::conv_algorithm_name(algorithm);
  if (a.json) {
    std::printf(
        "{\"op\":\"conv2d\",\"device\":\"%s\",\"conv\":\"%s\",\"h\":%lld,\"w\":%lld,"
        "\"algorithm\":\"%s\",\"nodes\":%zu,\"reps\":%d,\"gpu_ms\":%.3f,\"wall_ms\":%.3f,"
        "\"effective_gflops\":%.2f}\n",
        ctx.info().name.c_str(), p.str().c_str(), static_cast<long long>(a.h),
        static_cast<long long>(a.w), algo, node_count, a.reps, gpu, wall, flop / gpu / 1e6);
    return 0;
  }
  std::printf("device   %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
  std::printf("conv2d   %s on %lld x %lld -> %lld x %lld, algorithm %s (%zu nodes)\n",
              p.str().c_str(), static_cast<long long>(a.h), static_cast<long long>(a.w),
              static_cast<long long>(ho), static_cast<long long>(wo), algo, node_count);
  std::printf("time     %.2f ms GPU (median of %d), %.2f ms wall, min GPU %.2f ms\n", gpu, a.reps,
              wall, best);
  std::printf("rate     %.2f effective GFLOP/s (median), %.2f (best); direct conv %.3f GFLOP\n",
              flop / gpu / 1e6, flop / best / 1e6, flop / 1e9);
  if (a.nodes)
    for (const auto& [type, ms] : by_type)
      std::printf("  %-18s %9.2f ms (median), %9.2f ms (min)\n", type.c_str(), median(ms),
                  *std::min_element(ms.begin(), ms.end()));
  std::printf("check    256 sampled outputs, max relative error %.2e\n", worst);
  return 0;
}

}  // namespace pvn3d::bench
