#include "kernels/point_checks.h"

#include <stdexcept>

namespace pvn3d::kernels {

void require_dtype(const TensorDesc& d, DType t, const std::string& what) {
  if (d.dtype != t)
    throw std::invalid_argument(what + " must be " + dtype_name(t) + ", got " + d.str());
}

void require_xyz(const TensorDesc& d, const std::string& what) {
  require_dtype(d, DType::kF32, what);
  if (d.shape.rank() != 2 || d.shape[0] != 3)
    throw std::invalid_argument(what + " must be [3, N] (rows x, y, z), got " + d.shape.str());
}

uint32_t to_u32(int64_t v, const std::string& what) {
  if (v < 0 || v > static_cast<int64_t>(UINT32_MAX))
    throw std::invalid_argument(what + " = " + std::to_string(v) + " is out of range");
  return static_cast<uint32_t>(v);
}

}  // namespace pvn3d::kernels
