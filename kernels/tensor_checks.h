// Input checks shared by the ops of kernels/: each throws std::invalid_argument with a message
// that names the input and says what is wrong (the graph prefixes the node's name). Point
// coordinates are 3 x N f32 (row 0 = x), index tensors i32; every size handed to a shader fits
// its 32-bit push constants.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/tensor.h"

namespace pvn3d::kernels {

inline void expect_input_count(const std::vector<TensorDesc>& in, size_t n, const char* names) {
  if (in.size() != n)
    throw std::invalid_argument("takes " + std::to_string(n) + " inputs (" + names + "), got " +
                                std::to_string(in.size()));
}

inline void expect_dtype(const TensorDesc& d, DType t, const std::string& what) {
  if (d.dtype != t)
    throw std::invalid_argument(what + " must be " + dtype_name(t) + ", got " + d.str());
}

// `d` must be exactly `shape` with dtype `t`.
inline void expect_desc(const TensorDesc& d, const TensorDesc& want, const std::string& what) {
  if (d != want) throw std::invalid_argument(what + " must be " + want.str() + ", got " + d.str());
}

// `d` must be a [3, N] f32 tensor of point coordinates.
inline void expect_xyz(const TensorDesc& d, const std::string& what) {
  expect_dtype(d, DType::kF32, what);
  if (d.shape.rank() != 2 || d.shape[0] != 3)
    throw std::invalid_argument(what + " must be [3, N] (rows x, y, z), got " + d.shape.str());
}

inline void expect_rank(const TensorDesc& d, size_t rank, const std::string& what) {
  if (d.shape.rank() != rank)
    throw std::invalid_argument(what + " must have rank " + std::to_string(rank) + ", got " +
                                d.str());
}

// An op parameter that must be at least 1 (channels, kernel sizes, strides, counts).
inline void expect_positive(int64_t v, const std::string& what) {
  if (v <= 0) throw std::invalid_argument(what + " = " + std::to_string(v) + " must be positive");
}

// An op parameter that must not be negative (paddings, offsets).
inline void expect_non_negative(int64_t v, const std::string& what) {
  if (v < 0)
    throw std::invalid_argument(what + " = " + std::to_string(v) + " must not be negative");
}

// A size or index handed to a shader (push constants are 32-bit); throws naming `what`.
inline int32_t checked_i32(int64_t v, const std::string& what) {
  if (v < 0 || v > INT32_MAX)
    throw std::invalid_argument(what + " = " + std::to_string(v) + " is out of range");
  return static_cast<int32_t>(v);
}

inline uint32_t checked_u32(int64_t v, const std::string& what) {
  if (v < 0 || v > static_cast<int64_t>(UINT32_MAX))
    throw std::invalid_argument(what + " = " + std::to_string(v) + " is out of range");
  return static_cast<uint32_t>(v);
}

// Index arithmetic in the shaders is 32-bit; keep every count well inside it.
inline void expect_count_fits(int64_t n, const std::string& what) {
  if (n > (int64_t{1} << 30))
    throw std::invalid_argument(what + " has " + std::to_string(n) +
                                " elements, more than the 2^30 this op supports");
}

}  // namespace pvn3d::kernels
