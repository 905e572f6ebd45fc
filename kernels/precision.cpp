#include "kernels/precision.h"

#include <stdexcept>

#include "runtime/device_info.h"
#include "runtime/error.h"

namespace pvn3d::kernels {

const char* precision_name(Precision p) {
  return enum_name(kPrecisionNames, p);
}

Precision parse_precision(const std::string& name) {
  return parse_enum(kPrecisionNames, name, "precision");
}

DType feature_dtype(Precision p, const DeviceInfo& device) {
  switch (p) {
    case Precision::kFp32:
      return DType::kF32;
    case Precision::kFp16:
      if (!device.supports_fp16_storage())
        throw Error(
            "precision fp16 needs 16-bit storage buffers (storageBuffer16BitAccess), "
            "which device '" +
            device.name + "' does not have; use fp32");
      return DType::kF16;
    case Precision::kAuto:
      break;
  }
  return !device.is_cpu() && device.supports_fp16_storage() ? DType::kF16 : DType::kF32;
}

void expect_feature(const TensorDesc& d, const std::string& what) {
  if (!is_float(d.dtype)) throw std::invalid_argument(what + " must be f32 or f16, got " + d.str());
}

void expect_same_precision(const TensorDesc& d, DType features, const std::string& what) {
  if (d.dtype != features)
    throw std::invalid_argument(what + " must be " + dtype_name(features) +
                                " like the features it goes with, got " + d.str());
}

void require_fp16_storage(const OpRecorder& rec, const std::string& op) {
  if (!rec.device().supports_fp16_storage())
    throw Error(op +
                ": f16 features need 16-bit storage buffers (storageBuffer16BitAccess), "
                "which device '" +
                rec.device().name + "' does not have; use fp32");
}

const ShaderRef& feature_shader(const OpRecorder& rec, DType features, const ShaderRef& fp32,
                                const ShaderRef& fp16, const std::string& op) {
  if (features != DType::kF16) return fp32;
  require_fp16_storage(rec, op);
  return fp16;
}

VkFormat feature_texel_format(DType features, int components) {
  const bool half = features == DType::kF16;
  if (components == 4) return half ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R32G32B32A32_SFLOAT;
  return half ? VK_FORMAT_R16_SFLOAT : VK_FORMAT_R32_SFLOAT;
}

}  // namespace pvn3d::kernels
