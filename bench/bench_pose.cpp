// pvn3d-bench-pose: times the pre- and post-processing ops on the device with GPU timestamps.
//
//   pvn3d-bench-pose mean_shift [--n 12288] [--groups 1] [--batches 1] [--iterations 300]
//                               [--workgroups 0] [--reps 3] [--warmup 1]
//
// mean_shift: N slots split evenly into `groups` problems of PVN3D-like centre votes (a Gaussian
// cluster, sigma 1 cm, plus 10 % outliers in a 0.5 m cube) in each of `batches` batches. The
// modes are checked against the cluster centres (within 5 mm) before any number is printed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "kernels/mean_shift.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace {

using namespace pvn3d;

struct Args {
  std::string op;
  int64_t n = 12288, groups = 1, batches = 1;
  int iterations = 300, reps = 3, warmup = 1;
  uint32_t workgroups = 0;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "pvn3d-bench-pose: " << why
            << "\nusage: pvn3d-bench-pose mean_shift [--n N] [--groups G] [--batches B] "
               "[--iterations I] [--workgroups W] [--reps R] "
               "[--warmup W]\n";
  std::exit(2);
}

int64_t positive(const std::string& flag, const char* value) {
  char* end = nullptr;
  long long v = std::strtoll(value, &end, 10);
  if (end == value || *end != '\0' || v <= 0)
    usage(flag + " needs a positive integer, got '" + value + "'");
  return v;
}

Args parse(int argc, char** argv) {
  if (argc < 2) usage("no op given");
  Args a;
  a.op = argv[1];
  if (a.op != "mean_shift") usage("unknown op '" + a.op + "'");
  for (int i = 2; i < argc; ++i) {
    std::string f = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage(f + " needs a value");
      return argv[++i];
    };
    if (f == "--n")
      a.n = positive(f, next());
    else if (f == "--groups")
      a.groups = positive(f, next());
    else if (f == "--batches")
      a.batches = positive(f, next());
    else if (f == "--iterations")
      a.iterations = static_cast<int>(positive(f, next()));
    else if (f == "--workgroups")
      a.workgroups = static_cast<uint32_t>(positive(f, next()));
    else if (f == "--reps")
      a.reps = static_cast<int>(positive(f, next()));
    else if (f == "--warmup")
      a.warmup = static_cast<int>(std::strtol(next(), nullptr, 10));
    else
      usage("unknown flag '" + f + "'");
  }
  if (a.groups > a.n) usage("--groups must not exceed --n");
  return a;
}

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

  std::vector<double> gpu_ms, wall_ms;
  for (int r = 0; r < a.warmup + a.reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    plan.run();
    double wall =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (r < a.warmup) continue;
    wall_ms.push_back(wall);
    gpu_ms.push_back(plan.profile().at(0).ms);
  }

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

}  // namespace

int main(int argc, char** argv) {
  Args a = parse(argc, argv);
  try {
    return bench_mean_shift(a);
  } catch (const std::exception& e) {
    std::cerr << "pvn3d-bench-pose: " << e.what() << "\n";
    return 1;
  }
}
