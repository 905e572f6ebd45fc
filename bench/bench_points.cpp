// pvn3d-bench-points: times the point-branch ops on the device with GPU timestamps.
//
//   pvn3d-bench-points fps        [--n 12288] [--npoint 2048] [--variant auto|loop|step]
//                                 [--local L] [--groups G]
//   pvn3d-bench-points ball_query [--n 12288] [--npoint 2048] [--scales 0.0175:16,0.025:32]
//                                 [--separate] [--ball-variant auto|invocation|subgroup]
//   pvn3d-bench-points scaling    [--ns 4096,8192,12288,24576] [--npoint 2048] [--scales ...]
//   pvn3d-bench-points heads      [--n 12288] [--global fold|broadcast] [--config full|tiny]
//   pvn3d-bench-points branch     [--n 12288] [--config full|tiny]
//   common: [--reps 5] [--warmup 1]
//
// The clouds are a synthetic RGB-D frame (bench/scene_cloud.h); FPS and ball query centres come
// from the network's own sampling. Every result is checked against the CPU reference (indices
// exactly; heads and branch at sampled points) before a number is printed.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "bench/bench_points.h"
#include "runtime/context.h"

namespace {

using namespace pvn3d;
using bench::Args;

[[noreturn]] void usage(const std::string& why) {
  std::cerr
      << "pvn3d-bench-points: " << why
      << "\nusage: pvn3d-bench-points fps|ball_query|scaling|heads|branch [--n N] "
         "[--ns N1,N2,...] [--npoint P] [--variant auto|loop|step] [--local L] "
         "[--groups G] [--scales r:k,...] [--separate] [--ball-variant auto|invocation|subgroup] "
         "[--global fold|broadcast] [--config full|tiny] "
         "[--reps R] [--warmup W]\n";
  std::exit(2);
}

int64_t positive(const std::string& flag, const std::string& value) {
  char* end = nullptr;
  long long v = std::strtoll(value.c_str(), &end, 10);
  if (end == value.c_str() || *end != '\0' || v <= 0)
    usage(flag + " needs a positive integer, got '" + value + "'");
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep))
    parts.push_back(part);
  return parts;
}

Args parse(int argc, char** argv) {
  if (argc < 2) usage("no op given");
  Args a;
  a.op = argv[1];
  if (a.op != "fps" && a.op != "ball_query" && a.op != "scaling" && a.op != "heads" &&
      a.op != "branch")
    usage("unknown op '" + a.op + "'");
  for (int i = 2; i < argc; ++i) {
    std::string f = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage(f + " needs a value");
      return argv[++i];
    };
    if (f == "--n") {
      a.n = positive(f, next());
    } else if (f == "--ns") {
      a.ns.clear();
      for (const std::string& v : split(next(), ','))
        a.ns.push_back(positive(f, v));
    } else if (f == "--npoint") {
      a.npoint = positive(f, next());
    } else if (f == "--local") {
      a.fps.local = static_cast<uint32_t>(positive(f, next()));
    } else if (f == "--groups") {
      a.fps.groups = static_cast<uint32_t>(positive(f, next()));
    } else if (f == "--reps") {
      a.reps = static_cast<int>(positive(f, next()));
    } else if (f == "--warmup") {
      a.warmup = static_cast<int>(std::strtol(next().c_str(), nullptr, 10));
    } else if (f == "--ball-variant") {
      try {
        a.ball = kernels::parse_ball_query_variant(next());
      } catch (const std::exception& e) {
        usage(e.what());
      }
    } else if (f == "--separate") {
      a.separate = true;
    } else if (f == "--variant") {
      try {
        a.fps.variant = kernels::parse_fps_variant(next());
      } catch (const std::exception& e) {
        usage(e.what());
      }
    } else if (f == "--scales") {
      a.scales.clear();
      for (const std::string& s : split(next(), ',')) {
        const auto rk = split(s, ':');
        if (rk.size() != 2) usage("--scales takes radius:nsample,...");
        a.scales.push_back({std::strtof(rk[0].c_str(), nullptr), positive(f, rk[1])});
      }
    } else if (f == "--config") {
      const std::string v = next();
      if (v != "full" && v != "tiny") usage("--config takes full or tiny");
      a.tiny = v == "tiny";
    } else if (f == "--global") {
      const std::string v = next();
      if (v != "fold" && v != "broadcast") usage("--global takes fold or broadcast");
      a.global = v == "fold" ? GlobalFeature::kFoldIntoHeads : GlobalFeature::kBroadcast;
    } else {
      usage("unknown flag '" + f + "'");
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  try {
    if (a.op == "fps") return bench::bench_fps(a);
    if (a.op == "ball_query") return bench::bench_ball_query(a);
    if (a.op == "scaling") return bench::bench_scaling(a);
    if (a.op == "heads") return bench::bench_heads(a);
    return bench::bench_branch(a);
  } catch (const std::exception& e) {
    std::cerr << "pvn3d-bench-points: " << e.what() << "\n";
    return 1;
  }
}
