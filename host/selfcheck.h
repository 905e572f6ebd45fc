// A small end-to-end check of the device: builds a graph that exercises every kernel we have,
// runs it and compares it with the CPU references. `pvn3d selfcheck` prints the report.
#pragma once

#include <string>

#include "runtime/context.h"

namespace pvn3d {

struct SelfCheckReport {
  bool passed = false;
  double max_abs_error = 0;
  double run_ms = 0;
  size_t nodes = 0;
  size_t dispatches = 0;
  size_t barriers = 0;
  size_t planned_bytes = 0;
  size_t naive_bytes = 0;
  std::string details;  // one line per output
};

SelfCheckReport run_self_check(Context& ctx);

}  // namespace pvn3d
