// Tensor descriptions: shape and element type. Layouts are dense and row-major (the last
// dimension is contiguous): images C x H x W, points C x N, grouped points C x npoint x nsample.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace pvn3d {

// kF16: IEEE half, the storage type of activations and weights in fp16 plans (arithmetic stays
// fp32 in the shaders, see shaders/include/precision.glsl).
enum class DType : uint8_t { kF32, kI32, kU32, kF16 };

const char* dtype_name(DType t);
constexpr size_t dtype_size(DType t) {
  return t == DType::kF16 ? 2 : 4;
}
// f32 or f16: the element types a feature tensor may have.
constexpr bool is_float(DType t) {
  return t == DType::kF32 || t == DType::kF16;
}

class Shape {
 public:
  Shape() = default;
  Shape(std::initializer_list<int64_t> dims) : dims_(dims) {}
  explicit Shape(std::vector<int64_t> dims) : dims_(std::move(dims)) {}

  size_t rank() const { return dims_.size(); }
  int64_t operator[](size_t i) const { return dims_.at(i); }
  const std::vector<int64_t>& dims() const { return dims_; }
  // Product of all dimensions (1 for rank 0).
  int64_t numel() const;
  // Product of dimensions [first, rank).
  int64_t numel_from(size_t first) const;
  std::string str() const;  // "[64, 120, 160]"
  bool operator==(const Shape& o) const { return dims_ == o.dims_; }
  bool operator!=(const Shape& o) const { return dims_ != o.dims_; }

 private:
  std::vector<int64_t> dims_;
};

struct TensorDesc {
  Shape shape;
  DType dtype = DType::kF32;

  size_t bytes() const { return static_cast<size_t>(shape.numel()) * dtype_size(dtype); }
  std::string str() const;  // "[64, 100] f32"
  bool operator==(const TensorDesc& o) const { return shape == o.shape && dtype == o.dtype; }
  bool operator!=(const TensorDesc& o) const { return !(*this == o); }
};

inline TensorDesc f32(Shape s) {
  return {std::move(s), DType::kF32};
}
inline TensorDesc f16(Shape s) {
  return {std::move(s), DType::kF16};
}
inline TensorDesc i32(Shape s) {
  return {std::move(s), DType::kI32};
}

}  // namespace pvn3d
