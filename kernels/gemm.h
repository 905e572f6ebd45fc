// The shared MLP / 1x1 convolution as a GEMM: out = act(W x + b), x is K x N (or K x A x B, the
// trailing dimensions flattened into N), W is M x K (PyTorch's [out, in] weight), out is M x N
// with x's trailing dimensions.
//
// Two shaders implement it (see bench/RESULTS.md for why): gemm_texel for CPU Vulkan (register
// blocking through texel buffers) and gemm_tiled for GPUs (shared-memory tiles). Both read W
// packed as K x Mpad (transposed, Mpad = M rounded up to 8, zero padded).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/enum_names.h"
#include "runtime/graph.h"

namespace pvn3d::kernels {

// kTexel: gemm_texel with 8 x 8 outputs per invocation; kTexel8x4 / 4x8 / 4x4 the same shader
// with smaller blocks (rows x columns of Y), fewer registers for fewer FMAs per fetch.
enum class GemmVariant { kAuto, kTexel, kTexel8x4, kTexel4x8, kTexel4x4, kTiled };
inline constexpr EnumName<GemmVariant> kGemmVariantNames[] = {
    {GemmVariant::kAuto, "auto"},         {GemmVariant::kTexel, "texel"},
    {GemmVariant::kTexel8x4, "texel8x4"}, {GemmVariant::kTexel4x8, "texel4x8"},
    {GemmVariant::kTexel4x4, "texel4x4"}, {GemmVariant::kTiled, "tiled"}};
// The texel variants, the 8 x 8 block first.
inline constexpr GemmVariant kGemmTexelVariants[] = {
    GemmVariant::kTexel, GemmVariant::kTexel8x4, GemmVariant::kTexel4x8, GemmVariant::kTexel4x4};
bool is_texel_variant(GemmVariant v);

const char* gemm_variant_name(GemmVariant v);
// Throws std::invalid_argument listing the valid names.
GemmVariant parse_gemm_variant(const std::string& name);

struct GemmOptions {
  bool relu = false;
  // kAuto: the context's "gemm" variant override (PVN3D_GEMM=texel|texel8x4|texel4x8|texel4x4|
  // tiled) when set; else, when the context autotunes, the fastest variant measured for this
  // shape (kernels/gemm_tuning.h); else gemm_texel on CPU devices, gemm_tiled elsewhere.
  GemmVariant variant = GemmVariant::kAuto;
};

class GemmOp : public Op {
 public:
  GemmOp(int64_t m, int64_t k, GemmOptions options);
  std::string type() const override { return options_.relu ? "gemm_relu" : "gemm"; }
  // Inputs: x [K, ...] f32 or f16, packed weights [K, Mpad] and packed bias [Mpad] of x's dtype;
  // the output has x's dtype.
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
  double flops(const std::vector<TensorDesc>& in,
               const std::vector<TensorDesc>& out) const override;
  // The variant record() uses on `device`, given N and the features' dtype.
  GemmVariant resolve(const OpRecorder& rec, int64_t n, DType features) const;

 private:
  // The tuner's choice for this shape (the context autotunes).
  GemmVariant tuned(const OpRecorder& rec, int64_t n, DType features) const;

  int64_t m_, k_, mpad_;
  GemmOptions options_;
};

int64_t gemm_padded_rows(int64_t m);
// W (M x K, row-major) to the K x Mpad layout the shaders read.
std::vector<float> pack_gemm_weights(std::span<const float> w, int64_t m, int64_t k);

// Adds the packed weight and bias as constants "<name>.weight" and "<name>.bias" (stored in x's
// dtype) and the node.
// `bias` may be empty (no bias). The output is a new tensor, or `into` (a declared tensor or view
// of the output's shape, e.g. a slice of a concatenation) when it is valid. Throws GraphError
// when sizes do not match M and K.
TensorId add_gemm(Graph& g, const std::string& name, TensorId x, std::span<const float> w,
                  std::span<const float> bias, int64_t m, int64_t k, GemmOptions options = {},
                  TensorId into = {});

// CPU reference (double accumulation): out[m, n] = act(sum_k w[m, k] x[k, n] + bias[m]).
std::vector<float> gemm_reference(std::span<const float> x, int64_t k, int64_t n,
                                  std::span<const float> w, std::span<const float> bias, int64_t m,
                                  bool relu);

}  // namespace pvn3d::kernels
