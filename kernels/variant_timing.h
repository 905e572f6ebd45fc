// How the ops' variant timings (kernels/gemm_tuning.h, kernels/conv2d_tuning.h) read a plan's
// time: one untimed warm-up run (first-dispatch compilation, cold caches), then the fastest of
// `reps` runs by the sum of the nodes' GPU timestamps. The plan must be made with
// PlanOptions::profile and have its inputs set.
#pragma once

#include <algorithm>
#include <limits>

#include "runtime/plan.h"

namespace pvn3d::kernels {

inline double fastest_profiled_run_ms(Plan& plan, int reps) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r <= reps; ++r) {
    plan.run();
    if (r == 0) continue;
    double ms = 0;
    for (const NodeProfile& n : plan.profile())
      ms += n.ms;
    best = std::min(best, ms);
  }
  return best;
}

}  // namespace pvn3d::kernels
