#include "runtime/tensor.h"

namespace pvn3d {

const char* dtype_name(DType t) {
  switch (t) {
    case DType::kF32:
      return "f32";
    case DType::kI32:
      return "i32";
    case DType::kU32:
      return "u32";
    case DType::kF16:
      return "f16";
  }
  return "?";
}

int64_t Shape::numel() const {
  return numel_from(0);
}

int64_t Shape::numel_from(size_t first) const {
  int64_t n = 1;
  for (size_t i = first; i < dims_.size(); ++i)
    n *= dims_[i];
  return n;
}

std::string Shape::str() const {
  std::string s = "[";
  for (size_t i = 0; i < dims_.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(dims_[i]);
  }
  return s + "]";
}

std::string TensorDesc::str() const {
  return shape.str() + " " + dtype_name(dtype);
}

}  // namespace pvn3d
