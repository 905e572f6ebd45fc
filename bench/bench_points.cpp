// pvn3d-bench-points: times the point-branch ops on the device with GPU timestamps.
//
//   pvn3d-bench-points fps        [--n 12288] [--npoint 2048] [--variant auto|loop|subgroup|step]
//                                 [--local L] [--groups G]
//   pvn3d-bench-points ball_query [--n 12288] [--npoint 2048] [--scales 0.0175:16,0.025:32]
//                                 [--separate] [--ball-variant auto|invocation|subgroup]
//   pvn3d-bench-points scaling    [--ns 4096,8192,12288,24576] [--npoint 2048] [--scales ...]
//   pvn3d-bench-points heads      [--n 12288] [--global fold|broadcast] [--config full|tiny]
//   pvn3d-bench-points branch     [--n 12288] [--config full|tiny]
//   common: [--reps 5] [--warmup 1]; pvn3d-bench-points MODE --help lists a mode's options
//
// The clouds are a synthetic RGB-D frame (bench/scene_cloud.h); FPS and ball query centres come
// from the network's own sampling. Every result is checked against the CPU reference (indices
// exactly; heads and branch at sampled points) before a number is printed.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "bench/bench_points.h"
#include "host/cli/cli_options.h"
#include "runtime/context.h"

namespace {

using namespace pvn3d;
using bench::Args;

constexpr const char* kFooter = "exit status: 0 done; 1 an error or a wrong result; 2 a bad option";

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep))
    parts.push_back(part);
  return parts;
}

int64_t positive(const std::string& option, const std::string& v) {
  long long x = 0;
  char* end = nullptr;
  x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x <= 0)
    throw cli::UsageError(option, "expected a positive integer, got '" + v + "'");
  return x;
}

std::vector<int64_t> parse_ns(const std::string& text) {
  std::vector<int64_t> ns;
  for (const std::string& v : split(text, ','))
    ns.push_back(positive("--ns", v));
  if (ns.empty()) throw cli::UsageError("--ns", "expected N1,N2,..., got '" + text + "'");
  return ns;
}

std::vector<kernels::BallQueryScale> parse_scales(const std::string& text) {
  std::vector<kernels::BallQueryScale> scales;
  for (const std::string& s : split(text, ',')) {
    const auto rk = split(s, ':');
    char* end = nullptr;
    const float r = rk.size() == 2 ? std::strtof(rk[0].c_str(), &end) : 0.0f;
    if (rk.size() != 2 || rk[0].empty() || *end != '\0' || !(r > 0) || !std::isfinite(r))
      throw cli::UsageError("--scales", "expected radius:nsample,..., got '" + text + "'");
    scales.push_back({r, positive("--scales", rk[1])});
  }
  if (scales.empty()) throw cli::UsageError("--scales", "expected radius:nsample,..., got ''");
  return scales;
}

// The option text of every mode, converted after parsing.
struct Text {
  std::string ns, scales, fps_variant = "auto", ball_variant = "auto", config = "full",
                          global = "fold";
};

void add_common(CLI::App& m, Args& a) {
  cli::configure_app(m, kFooter);
  m.add_option("--reps", a.reps, "timed repetitions (5)")->transform(cli::integer_in(1, 100000));
  m.add_option("--warmup", a.warmup, "untimed runs first (1)")
      ->transform(cli::integer_in(0, 100000));
}

void add_points(CLI::App& m, Args& a) {
  m.add_option("--n", a.n, "points in the cloud (12288)")->transform(cli::integer_in(1, 1 << 24));
}

void add_npoint(CLI::App& m, Args& a) {
  m.add_option("--npoint", a.npoint, "centres picked (2048)")
      ->transform(cli::integer_in(1, 1 << 24));
}

void add_fps(CLI::App& m, Args& a, Text& t) {
  m.add_option("--variant", t.fps_variant, "FPS: auto, loop, subgroup or step (auto)")
      ->check(cli::accepted_by(kernels::parse_fps_variant));
  m.add_option("--local", a.fps.local, "FPS workgroup size")->transform(cli::integer_in(1, 1024));
  m.add_option("--groups", a.fps.groups, "FPS workgroups")->transform(cli::integer_in(1, 1 << 16));
}

void add_ball(CLI::App& m, Args& a, Text& t) {
  m.add_option("--scales", t.scales, "ball query radius:nsample,... (SA1: 0.0175:16,0.025:32)");
  m.add_flag("--separate", a.separate, "one op per radius instead of one shared scan");
  m.add_option("--ball-variant", t.ball_variant, "auto, invocation or subgroup (auto)")
      ->check(cli::accepted_by(kernels::parse_ball_query_variant));
}

void add_config(CLI::App& m, Text& t) {
  m.add_option("--config", t.config, "full or tiny (full)")->check(cli::one_of({"full", "tiny"}));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"times the point-branch ops on the device; every result is checked first",
               "pvn3d-bench-points"};
  cli::configure_app(app, kFooter);
  app.require_subcommand(1);
  Args a;
  Text t;
  CLI::App* fps = app.add_subcommand("fps", "furthest point sampling");
  add_common(*fps, a), add_points(*fps, a), add_npoint(*fps, a), add_fps(*fps, a, t);
  CLI::App* ball = app.add_subcommand("ball_query", "ball query around FPS centres");
  add_common(*ball, a), add_points(*ball, a), add_npoint(*ball, a), add_ball(*ball, a, t);
  CLI::App* scaling = app.add_subcommand("scaling", "FPS and ball query over several N");
  add_common(*scaling, a), add_npoint(*scaling, a), add_fps(*scaling, a, t);
  add_ball(*scaling, a, t);
  scaling->add_option("--ns", t.ns, "the cloud sizes (4096,8192,12288,24576)");
  CLI::App* heads = app.add_subcommand("heads", "DenseFusion and the three heads");
  add_common(*heads, a), add_points(*heads, a), add_config(*heads, t);
  heads->add_option("--global", t.global, "fold (into the heads) or broadcast (fold)")
      ->check(cli::one_of({"fold", "broadcast"}));
  CLI::App* branch = app.add_subcommand("branch", "the whole PointNet++ branch");
  add_common(*branch, a), add_points(*branch, a), add_config(*branch, t), add_fps(*branch, a, t);
  if (const auto status = cli::parse_command_line(app, argc, argv)) return *status;
  a.op = app.get_subcommands().front()->get_name();
  return cli::run_tool("pvn3d-bench-points " + a.op, [&] {
    a.fps.variant = kernels::parse_fps_variant(t.fps_variant);
    a.ball = kernels::parse_ball_query_variant(t.ball_variant);
    if (!t.ns.empty()) a.ns = parse_ns(t.ns);
    if (!t.scales.empty()) a.scales = parse_scales(t.scales);
    a.tiny = t.config == "tiny";
    a.global = t.global == "fold" ? GlobalFeature::kFoldIntoHeads : GlobalFeature::kBroadcast;
    if (a.op == "fps") return bench::bench_fps(a);
    if (a.op == "ball_query") return bench::bench_ball_query(a);
    if (a.op == "scaling") return bench::bench_scaling(a);
    if (a.op == "heads") return bench::bench_heads(a);
    return bench::bench_branch(a);
  });
}
