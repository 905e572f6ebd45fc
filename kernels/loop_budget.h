// The loop budget (docs/developing.md, "The loop budget"): on a device whose driver silently ends
// a SIMD group's loops after DeviceInfo::loop_budget iterations (lavapipe before Mesa 25), an op
// refuses, by name, a shape whose worst case would pass it, rather than return wrong results.
// `worst` is the most loop iterations one SIMD group of the op's shader can run in one dispatch,
// counted as docs/developing.md says (every run of a loop body, lanes and loops sharing the count,
// at least one run for every loop the group reaches).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "runtime/op.h"

namespace pvn3d::kernels {

inline void expect_within_loop_budget(const OpRecorder& rec, uint64_t worst,
                                      const std::string& what) {
  const uint64_t budget = rec.device().loop_budget;
  if (budget != 0 && worst > budget)
    throw std::invalid_argument(what + " needs up to " + std::to_string(worst) +
                                " loop iterations per SIMD group, more than this driver's budget "
                                "of " +
                                std::to_string(budget) + " (" + rec.device().driver_info + ")");
}

}  // namespace pvn3d::kernels
