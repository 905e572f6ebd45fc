#include "runtime/op.h"

#include <algorithm>

#include "runtime/error.h"

namespace pvn3d {

std::array<uint32_t, 3> grid_1d(uint64_t items, uint32_t local, const DeviceLimits& limits) {
  const uint64_t groups = (items + local - 1) / local;
  const uint64_t max_x = limits.max_compute_workgroup_count[0];
  if (groups <= max_x) return {static_cast<uint32_t>(std::max<uint64_t>(groups, 1)), 1, 1};
  const uint64_t y = (groups + max_x - 1) / max_x;
  if (y > limits.max_compute_workgroup_count[1])
    throw GraphError("a dispatch of " + std::to_string(items) +
                     " items needs more workgroups than the device allows");
  // x * y may exceed `groups`; shaders bounds-check the flat index.
  const uint64_t x = (groups + y - 1) / y;
  return {static_cast<uint32_t>(x), static_cast<uint32_t>(y), 1};
}

}  // namespace pvn3d
