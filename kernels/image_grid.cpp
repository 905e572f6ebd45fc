#include "kernels/image_grid.h"

#include <string>

#include "runtime/error.h"

namespace pvn3d::kernels {

std::array<uint32_t, 3> image_grid(const Shape& chw, uint32_t local_x, const DeviceLimits& limits) {
  const std::array<int64_t, 3> groups = {(chw[2] + local_x - 1) / local_x, chw[1], chw[0]};
  for (int d = 0; d < 3; ++d)
    if (groups[d] < 1 || groups[d] > static_cast<int64_t>(limits.max_compute_workgroup_count[d]))
      throw GraphError("an image " + chw.str() + " needs " + std::to_string(groups[d]) +
                       " workgroups in dimension " + std::to_string(d) + ", outside 1.." +
                       std::to_string(limits.max_compute_workgroup_count[d]));
  return {static_cast<uint32_t>(groups[0]), static_cast<uint32_t>(groups[1]),
          static_cast<uint32_t>(groups[2])};
}

}  // namespace pvn3d::kernels
