// pvn3d-bench-ops: times single ops on the device with GPU timestamps.
//
//   pvn3d-bench-ops gemm [--m 1024] [--k 1792] [--n 12288] [--variant
//   auto|texel|texel8x4|texel4x8|texel4x4|tiled|subgroup|coopmat]
//                        [--relu] [--reps 5] [--warmup 1] [--json]
//   pvn3d-bench-ops conv2d [--cin 256] [--cout 256] [--h 60] [--w 80] [--k 3] ... (see
//                        bench/conv2d_bench.cpp)
//   pvn3d-bench-ops --help, pvn3d-bench-ops gemm --help: the options
//
// The result is checked at 256 sampled outputs against a double-precision dot product before any
// number is printed: a fast wrong kernel is not a result.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "bench/conv2d_bench.h"
#include "host/cli/cli_options.h"
#include "kernels/gemm.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace {

using namespace pvn3d;

struct Args {
  int64_t m = 1024, k = 1792, n = 12288;
  std::string variant_name = "auto";
  kernels::GemmVariant variant = kernels::GemmVariant::kAuto;
  bool relu = false;
  int reps = 5, warmup = 1;
  bool json = false;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

int bench_gemm(const Args& a) {
  Context ctx;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  std::vector<float> x(a.k * a.n), w(a.m * a.k), b(a.m);
  for (float& v : x)
    v = dist(rng);
  for (float& v : w)
    v = dist(rng) / std::sqrt(static_cast<float>(a.k));
  for (float& v : b)
    v = dist(rng);

  Graph g;
  TensorId xt = g.input("x", f32({a.k, a.n}));
  // gemm_coopmat rounds X and W to fp16 (kernels/gemm.h): only it is allowed to.
  const bool fp16 = a.variant == kernels::GemmVariant::kCoopMat;
  TensorId y =
      kernels::add_gemm(g, "gemm", xt, w, b, a.m, a.k,
                        {.relu = a.relu, .variant = a.variant, .allow_fp16_operands = fp16});
  g.output("y", y);
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("x", x);

  const bench::RunTimes times = bench::time_first_node(plan, a.warmup, a.reps);
  const std::vector<double>& gpu_ms = times.gpu_ms;
  const std::vector<double>& wall_ms = times.wall_ms;

  // Spot check.
  std::vector<float> out = plan.output("y");
  std::uniform_int_distribution<int64_t> pick_m(0, a.m - 1), pick_n(0, a.n - 1);
  double worst = 0;
  for (int s = 0; s < 256; ++s) {
    const int64_t i = pick_m(rng), j = pick_n(rng);
    double ref = b[i];
    for (int64_t c = 0; c < a.k; ++c)
      ref += static_cast<double>(w[i * a.k + c]) * x[c * a.n + j];
    if (a.relu) ref = std::max(ref, 0.0);
    const double err = std::fabs(out[i * a.n + j] - ref) / std::max(1.0, std::fabs(ref));
    worst = std::max(worst, std::isnan(out[i * a.n + j]) ? INFINITY : err);
  }
  // fp16 operands: each product off by up to 2^-10 relative, of random sign over K terms; 1e-2
  // still catches a wrong kernel (wrong tiles are off by O(1)).
  if (!(worst <= (fp16 ? 1e-2 : 1e-3))) {
    std::cerr << "pvn3d-bench-ops: gemm result is wrong (relative error " << worst << ")\n";
    return 1;
  }

  const double flop = 2.0 * a.m * a.k * a.n;
  const double gpu = median(gpu_ms), wall = median(wall_ms);
  const char* variant = kernels::gemm_variant_name(a.variant);
  if (a.json) {
    std::printf(
        "{\"op\":\"gemm\",\"device\":\"%s\",\"driver\":\"%s\",\"variant\":\"%s\",\"m\":%lld,"
        "\"k\":%lld,\"n\":%lld,\"reps\":%d,\"gpu_ms\":%.3f,\"wall_ms\":%.3f,\"gflops\":%.2f}\n",
        ctx.info().name.c_str(), ctx.info().driver_info.c_str(), variant,
        static_cast<long long>(a.m), static_cast<long long>(a.k), static_cast<long long>(a.n),
        a.reps, gpu, wall, flop / gpu / 1e6);
  } else {
    std::printf("device   %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
    std::printf("gemm     M=%lld K=%lld N=%lld%s, variant %s (override PVN3D_GEMM=%s)\n",
                static_cast<long long>(a.m), static_cast<long long>(a.k),
                static_cast<long long>(a.n), a.relu ? " relu" : "", variant,
                ctx.variant_override("gemm").c_str());
    std::printf("time     %.2f ms GPU (median of %d), %.2f ms wall, min GPU %.2f ms\n", gpu, a.reps,
                wall, *std::min_element(gpu_ms.begin(), gpu_ms.end()));
    std::printf("rate     %.2f GFLOP/s (median), %.2f GFLOP/s (best)\n", flop / gpu / 1e6,
                flop / *std::min_element(gpu_ms.begin(), gpu_ms.end()) / 1e6);
    std::printf("check    256 sampled outputs, max relative error %.2e\n", worst);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"times single ops on the device with GPU timestamps; every result is checked first",
               "pvn3d-bench-ops"};
  cli::configure_app(app, "exit status: 0 done; 1 an error or a wrong result; 2 a bad option");
  app.require_subcommand(1);
  Args a;
  CLI::App* gemm = app.add_subcommand("gemm", "one GEMM Y = W X + b (M x K times K x N)");
  cli::configure_app(*gemm, "exit status: 0 done; 1 an error or a wrong result; 2 a bad option");
  gemm->add_option("--m", a.m, "rows of W and Y (1024)")->transform(cli::integer_in(1, 1 << 20));
  gemm->add_option("--k", a.k, "columns of W, rows of X (1792)")
      ->transform(cli::integer_in(1, 1 << 20));
  gemm->add_option("--n", a.n, "columns of X and Y (12288)")
      ->transform(cli::integer_in(1, 1 << 24));
  gemm->add_option("--variant", a.variant_name,
                   "auto, texel, texel8x4, texel4x8, texel4x4, tiled, subgroup or coopmat "
                   "(coopmat: fp16 operands) (auto)")
      ->check(cli::accepted_by(kernels::parse_gemm_variant));
  gemm->add_flag("--relu", a.relu, "fuse a ReLU");
  gemm->add_option("--reps", a.reps, "timed repetitions (5)")
      ->transform(cli::integer_in(1, 100000));
  gemm->add_option("--warmup", a.warmup, "untimed runs first (1)")
      ->transform(cli::integer_in(0, 100000));
  gemm->add_flag("--json", a.json, "one JSON line instead of the text");
  bench::Conv2dArgs conv;
  CLI::App* conv2d = app.add_subcommand("conv2d", bench::kConv2dSummary);
  cli::configure_app(*conv2d, "exit status: 0 done; 1 an error or a wrong result; 2 a bad option");
  bench::add_conv2d_options(*conv2d, conv);
  if (const auto status = cli::parse_command_line(app, argc, argv)) return *status;
  if (*conv2d)
    return cli::run_tool("pvn3d-bench-ops conv2d", [&] { return bench::bench_conv2d(conv); });
  a.variant = kernels::parse_gemm_variant(a.variant_name);
  return cli::run_tool("pvn3d-bench-ops gemm", [&] { return bench_gemm(a); });
}
