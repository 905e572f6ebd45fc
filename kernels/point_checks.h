// Input checks shared by the point-cloud ops (furthest_point_sample, ball_query, group_points,
// three_nn, ...): coordinates are 3 x N f32 (row 0 = x), index tensors are i32, every count fits
// the u32 push constants the shaders take.
#pragma once

#include <cstdint>
#include <string>

#include "runtime/tensor.h"

namespace pvn3d::kernels {

// Throws std::invalid_argument "<what> must be ..." unless `d` is a [3, N] f32 tensor.
void require_xyz(const TensorDesc& d, const std::string& what);
// Throws unless `d` has the dtype `t`.
void require_dtype(const TensorDesc& d, DType t, const std::string& what);
// `v` as u32; throws std::invalid_argument naming `what` when it does not fit.
uint32_t to_u32(int64_t v, const std::string& what);

}  // namespace pvn3d::kernels
