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
#include "kernels/conv2d.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace pvn3d::bench {

namespace {

using kernels::Activation;

struct Conv2dArgs {
  int64_t cin = 256, cout = 256, h = 60, w = 80, k = 3, stride = 1, pad = 1, dilation = 1;
  Activation act = Activation::kRelu;
  bool residual = false;
  kernels::Conv2dOptions options;
  int reps = 5, warmup = 1;
  bool nodes = false, json = false;
};

const char* kUsage =
    "usage: pvn3d-bench-ops conv2d [--cin C] [--cout C] [--h H] [--w W] [--k K] [--stride S]\n"
    "         [--pad P] [--dilation D] [--act none|relu|prelu] [--residual]\n"
    "         [--algorithm auto|direct|gemm|winograd2|winograd4] [--variant auto|texel|tiled]\n"
    "         [--gemm auto|texel|tiled] [--reps R] [--warmup W] [--nodes] [--json]\n";

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "pvn3d-bench-ops: " << why << "\n" << kUsage;
  std::exit(2);
}

Conv2dArgs parse(int argc, char** argv) {
  Conv2dArgs a;
  for (int i = 2; i < argc; ++i) {
    const std::string f = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage(f + " needs a value");
      return argv[++i];
    };
    auto number = [&](bool allow_zero) {
      const char* v = next();
      const int64_t n = allow_zero ? parse_non_negative(v) : parse_positive(v);
      if (n < 0)
        usage(f + " needs a " + (allow_zero ? "non-negative" : "positive") + " integer, got '" + v +
              "'");
      return n;
    };
    try {
      if (f == "--cin")
        a.cin = number(false);
      else if (f == "--cout")
        a.cout = number(false);
      else if (f == "--h")
        a.h = number(false);
      else if (f == "--w")
        a.w = number(false);
      else if (f == "--k")
        a.k = number(false);
      else if (f == "--stride")
        a.stride = number(false);
      else if (f == "--pad")
        a.pad = number(true);
      else if (f == "--dilation")
        a.dilation = number(false);
      else if (f == "--reps")
        a.reps = static_cast<int>(number(false));
      else if (f == "--warmup")
        a.warmup = static_cast<int>(number(true));
      else if (f == "--help") {
        std::cout << kUsage;
        std::exit(0);
      } else if (f == "--residual")
        a.residual = true;
      else if (f == "--nodes")
        a.nodes = true;
      else if (f == "--json")
        a.json = true;
      else if (f == "--act") {
        const std::string v = next();
        if (v == "none")
          a.act = Activation::kNone;
        else if (v == "relu")
          a.act = Activation::kRelu;
        else if (v == "prelu")
          a.act = Activation::kPrelu;
        else
          usage("unknown activation '" + v + "'");
      } else if (f == "--algorithm")
        a.options.algorithm = kernels::parse_conv_algorithm(next());
      else if (f == "--variant")
        a.options.variant = kernels::parse_conv2d_variant(next());
      else if (f == "--gemm")
        a.options.gemm = kernels::parse_gemm_variant(next());
      else
        usage("unknown flag '" + f + "'");
    } catch (const std::invalid_argument& e) {
      usage(e.what());
    }
  }
  return a;
}

}  // namespace

int bench_conv2d(int argc, char** argv) {
  const Conv2dArgs a = parse(argc, argv);
  kernels::Conv2dParams p =
      kernels::Conv2dParams::square(a.cin, a.cout, a.k, a.stride, a.pad, a.dilation);
  p.activation = a.act;
  p.residual = a.residual;
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    usage(e.what());
  }
  const int64_t ho = p.out_h(a.h), wo = p.out_w(a.w);
  if (ho <= 0 || wo <= 0) usage("the image is smaller than the kernel");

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
      a.act == Activation::kPrelu ? std::vector<float>{0.2f} : std::vector<float>{};

  Context ctx;
  Graph g;
  TensorId xt = g.input("x", f32({a.cin, a.h, a.w}));
  TensorId rt = a.residual ? g.input("r", f32({a.cout, ho, wo})) : TensorId{};
  const kernels::ConvAlgorithm algorithm = kernels::choose_conv_algorithm(p, a.options);
  TensorId y = kernels::add_conv2d(g, "conv", xt, p, {w, b, slope}, rt, {}, a.options);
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
    ref = kernels::apply_activation(a.act, static_cast<float>(ref), slope.empty() ? 0 : slope[0]);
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
