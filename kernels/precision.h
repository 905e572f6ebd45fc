// How an op follows its features' precision. A feature tensor (activations, and the weights and
// biases that multiply them) is f32 or f16; every op of the network's feature path takes either,
// gives its output the features' dtype, and runs the matching shader variant: <name>_fp16, built
// from the same source with fp16 storage and fp32 arithmetic (shaders/include/precision.glsl).
// Coordinates, distances and indices stay f32 / i32 in both.
#pragma once

#include <string>

#include "kernels/shader_library.h"
#include "runtime/device_info.h"
#include "runtime/enum_names.h"
#include "runtime/op.h"
#include "runtime/tensor.h"

namespace pvn3d::kernels {

// A plan's precision: how its network stores features. kAuto: fp32 on CPU devices (lavapipe
// computes in fp32 either way and its fp32 path is the measured one, bench/RESULTS.md), fp16 on
// GPUs that have 16-bit storage buffers (half the bytes moved), fp32 on the others.
enum class Precision { kAuto, kFp32, kFp16 };
inline constexpr EnumName<Precision> kPrecisionNames[] = {
    {Precision::kAuto, "auto"}, {Precision::kFp32, "fp32"}, {Precision::kFp16, "fp16"}};
const char* precision_name(Precision p);
// Throws std::invalid_argument listing the valid names.
Precision parse_precision(const std::string& name);
// The feature dtype `p` gives on `device`; throws pvn3d::Error for kFp16 on a device without
// 16-bit storage buffers, naming the device.
DType feature_dtype(Precision p, const DeviceInfo& device);

// `d` must be f32 or f16; throws std::invalid_argument naming `what`.
void expect_feature(const TensorDesc& d, const std::string& what);
// `d` must have the dtype `features` has (the op's weights, biases, residuals and the tensors
// it concatenates with); throws std::invalid_argument naming `what`.
void expect_same_precision(const TensorDesc& d, DType features, const std::string& what);

// Throws pvn3d::Error naming `op` unless the device has 16-bit storage buffers.
void require_fp16_storage(const OpRecorder& rec, const std::string& op);

// The variant of a shader for `features`: `fp32` for kF32, `fp16` for kF16. For kF16 the device
// must have 16-bit storage buffers; throws pvn3d::Error naming `op` otherwise.
const ShaderRef& feature_shader(const OpRecorder& rec, DType features, const ShaderRef& fp32,
                                const ShaderRef& fp16, const std::string& op);

// The uniform-texel-buffer format that reads a feature tensor as vec4 (`components` 4) or float
// (`components` 1): rgba32f / r32f, or rgba16f / r16f for f16 (widened to fp32 by texelFetch).
VkFormat feature_texel_format(DType features, int components);

}  // namespace pvn3d::kernels
