// pvn3d-bench-points: the modes and what they share (arguments, timing).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "host/fusion_heads.h"
#include "kernels/ball_query.h"
#include "kernels/furthest_point_sample.h"
#include "runtime/plan.h"

namespace pvn3d::bench {

struct Args {
  std::string op;
  int64_t n = 12288, npoint = 2048;
  std::vector<int64_t> ns = {4096, 8192, 12288, 24576};  // scaling
  kernels::FpsOptions fps;
  std::vector<kernels::BallQueryScale> scales = {{0.0175f, 16}, {0.025f, 32}};  // SA1
  bool separate = false;  // ball_query: one op per radius instead of one shared scan
  kernels::BallQueryVariant ball = kernels::BallQueryVariant::kAuto;
  GlobalFeature global = GlobalFeature::kFoldIntoHeads;
  bool tiny = false;  // heads, branch: NetworkConfig::tiny() instead of full()
  int reps = 5, warmup = 1;
};

struct Timing {
  double median_ms = 0, min_ms = 0;
  // CPU time of the whole process per run (user + system, every thread: on a CPU driver that is
  // the work itself, and it barely moves when other processes share the cores; wall-clock GPU
  // timestamps grow with every process that competes).
  double cpu_median_ms = 0, cpu_min_ms = 0;
};

// Runs `plan` warmup + reps times; the GPU time of all nodes together (Plan::profile()) and the
// process's CPU time per run.
Timing time_plan(Plan& plan, const Args& a);
void print_timing(const Timing& t, int reps);
// The same for the nodes whose name starts with `prefix`, from the last run.
double profiled_ms(const Plan& plan, const std::string& prefix);
// Prints the device line.
void print_device(const Context& ctx);

int bench_fps(const Args& a);
int bench_ball_query(const Args& a);
int bench_scaling(const Args& a);
int bench_heads(const Args& a);
int bench_branch(const Args& a);

}  // namespace pvn3d::bench
