// Small helpers shared by the bench tools: statistics and timed runs of a plan. (Options:
// host/cli/cli_options.h.)
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include "runtime/plan.h"

namespace pvn3d::bench {

// `warmup` untimed runs, then `reps` timed ones: the first node's GPU time (the plan must be
// compiled with profile = true) and the wall time of each run, in ms.
struct RunTimes {
  std::vector<double> gpu_ms, wall_ms;
};
inline RunTimes time_first_node(Plan& plan, int warmup, int reps) {
  RunTimes t;
  for (int r = 0; r < warmup + reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    plan.run();
    const double wall =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (r < warmup) continue;
    t.wall_ms.push_back(wall);
    t.gpu_ms.push_back(plan.profile().at(0).ms);
  }
  return t;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace pvn3d::bench
