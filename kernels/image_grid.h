// Workgroup counts for one invocation per element of a C x H x W image: x along W (local_x per
// group), y along H, z along C. Shaders read their pixel straight from gl_GlobalInvocationID,
// which spares the per-element integer divisions of a flat index (lavapipe runs vector integer
// division one lane at a time).
#pragma once

#include <array>
#include <cstdint>

#include "runtime/device_info.h"
#include "runtime/tensor.h"

namespace pvn3d::kernels {

// Throws GraphError when H or C exceed the device's workgroup count limits.
std::array<uint32_t, 3> image_grid(const Shape& chw, uint32_t local_x, const DeviceLimits& limits);

}  // namespace pvn3d::kernels
