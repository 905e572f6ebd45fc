// pvn3d-bench-points: times the point-branch ops on the device with GPU timestamps.
//
//   pvn3d-bench-points fps [--n 12288] [--npoint 2048] [--variant auto|loop|step] [--local L]
//                          [--groups G] [--reps 5] [--warmup 1]
//
// Every result is checked against the CPU reference before a number is printed.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "bench/scene_cloud.h"
#include "kernels/furthest_point_sample.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace {

using namespace pvn3d;

struct Args {
  std::string op;
  int64_t n = 12288, npoint = 2048;
  kernels::FpsOptions fps;
  int reps = 5, warmup = 1;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "pvn3d-bench-points: " << why
            << "\nusage: pvn3d-bench-points fps [--n N] [--npoint P] [--variant auto|loop|step] "
               "[--local L] [--groups G] [--reps R] [--warmup W]\n";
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
  if (a.op != "fps") usage("unknown op '" + a.op + "'");
  for (int i = 2; i < argc; ++i) {
    std::string f = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage(f + " needs a value");
      return argv[++i];
    };
    if (f == "--n")
      a.n = positive(f, next());
    else if (f == "--npoint")
      a.npoint = positive(f, next());
    else if (f == "--local")
      a.fps.local = static_cast<uint32_t>(positive(f, next()));
    else if (f == "--groups")
      a.fps.groups = static_cast<uint32_t>(positive(f, next()));
    else if (f == "--reps")
      a.reps = static_cast<int>(positive(f, next()));
    else if (f == "--warmup")
      a.warmup = static_cast<int>(std::strtol(next(), nullptr, 10));
    else if (f == "--variant") {
      try {
        a.fps.variant = kernels::parse_fps_variant(next());
      } catch (const std::exception& e) {
        usage(e.what());
      }
    } else
      usage("unknown flag '" + f + "'");
  }
  return a;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct Timing {
  double median_ms = 0, min_ms = 0;
};

// Runs `plan` warmup + reps times; the GPU time of all nodes together.
Timing time_plan(Plan& plan, const Args& a) {
  std::vector<double> ms;
  for (int r = 0; r < a.warmup + a.reps; ++r) {
    plan.run();
    if (r < a.warmup) continue;
    double total = 0;
    for (const NodeProfile& p : plan.profile())
      total += p.ms;
    ms.push_back(total);
  }
  return {median(ms), *std::min_element(ms.begin(), ms.end())};
}

int bench_fps(const Args& a) {
  Context ctx;
  const std::vector<float> xyz = bench::scene_cloud(a.n);
  Graph g;
  TensorId x = g.input("xyz", f32({3, a.n}));
  kernels::FpsResult r = kernels::add_furthest_point_sample(g, "fps", x, a.npoint, a.fps);
  g.output("idx", r.idx);
  Plan plan(ctx, std::move(g), {.profile = true});
  plan.set_input("xyz", xyz);
  const Timing t = time_plan(plan, a);

  std::vector<int32_t> got(static_cast<size_t>(a.npoint));
  plan.read_output("idx", got);
  const auto want = kernels::furthest_point_sample_reference(xyz, a.n, a.npoint);
  if (got != want.idx) {
    size_t i = 0;
    while (got[i] == want.idx[i])
      ++i;
    std::cerr << "pvn3d-bench-points: fps indices are wrong from pick " << i << " on (" << got[i]
              << " instead of " << want.idx[i] << ")\n";
    return 1;
  }
  std::printf("device   %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver_info.c_str());
  std::printf("fps      N=%lld npoint=%lld variant %s local %u groups %u, %zu dispatches\n",
              static_cast<long long>(a.n), static_cast<long long>(a.npoint),
              kernels::fps_variant_name(a.fps.variant), a.fps.local, a.fps.groups,
              plan.dispatch_count());
  std::printf("time     %.2f ms GPU (median of %d), min %.2f ms\n", t.median_ms, a.reps, t.min_ms);
  std::printf("check    indices identical to the CPU reference\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a = parse(argc, argv);
  try {
    return bench_fps(a);
  } catch (const std::exception& e) {
    std::cerr << "pvn3d-bench-points: " << e.what() << "\n";
    return 1;
  }
}
