// 2-D convolution over a C x H x W image (batch 1), PyTorch's Conv2d semantics: any kernel size,
// stride, zero padding and dilation, with the bias (or a folded BatchNorm), an optional residual
// add and an activation fused in:
//
//   out[co, oy, ox] = act(b[co] + sum_{ci,ky,kx} w[co, ci, ky, kx] * x[ci, iy, ix] + res[co, oy,
//   ox]) iy = oy * stride_h - pad_h + ky * dilation_h   (and likewise ix), x = 0 outside the image.
//
// Conv2dOp is the direct convolution as an implicit GEMM (no im2col buffer: at 480 x 640 one would
// exceed lavapipe's 128 MiB binding). Two shaders implement it, chosen per device like the GEMM:
// conv2d (CPU Vulkan: register blocking through texel buffers) and conv2d_tiled (GPUs: shared-
// memory tiles). add_conv2d() also routes 1 x 1 convolutions to the GEMM and 3 x 3 stride-1
// convolutions to Winograd (kernels/conv2d_winograd.h); see ConvAlgorithm.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "kernels/gemm.h"
#include "runtime/enum_names.h"
#include "runtime/graph.h"

namespace pvn3d::kernels {

enum class Activation { kNone, kRelu, kPrelu };  // kPrelu: one shared slope, nn.PReLU()'s default
inline constexpr EnumName<Activation> kActivationNames[] = {
    {Activation::kNone, "none"}, {Activation::kRelu, "relu"}, {Activation::kPrelu, "prelu"}};

struct Conv2dParams {
  int64_t in_channels = 0, out_channels = 0;
  int64_t kernel_h = 1, kernel_w = 1;
  int64_t stride_h = 1, stride_w = 1;
  int64_t pad_h = 0, pad_w = 0;
  int64_t dilation_h = 1, dilation_w = 1;
  Activation activation = Activation::kNone;
  bool residual = false;  // adds a tensor of the output's shape before the activation

  // A square kernel with the same stride, padding and dilation in both directions.
  static Conv2dParams square(int64_t in, int64_t out, int64_t kernel, int64_t stride = 1,
                             int64_t pad = 0, int64_t dilation = 1);
  int64_t out_h(int64_t h) const;
  int64_t out_w(int64_t w) const;
  int64_t gemm_k() const { return in_channels * kernel_h * kernel_w; }
  // Throws std::invalid_argument naming the field when a size is out of range.
  void validate() const;
  std::string str() const;  // "3->64 k7x7 s2x2 p3x3 d1x1 relu"
  // Multiply-adds x 2 of the direct convolution producing an out_h x out_w map.
  double direct_flops(int64_t out_h, int64_t out_w) const;
};

const char* activation_name(Activation a);

enum class Conv2dVariant { kAuto, kTexel, kTiled };
inline constexpr EnumName<Conv2dVariant> kConv2dVariantNames[] = {{Conv2dVariant::kAuto, "auto"},
                                                                  {Conv2dVariant::kTexel, "texel"},
                                                                  {Conv2dVariant::kTiled, "tiled"}};
const char* conv2d_variant_name(Conv2dVariant v);
// Throws std::invalid_argument listing the valid names.
Conv2dVariant parse_conv2d_variant(const std::string& name);

// The direct convolution. Inputs: x [Cin, H, W], packed weight [Cin*KH*KW, Coutpad] (the GEMM's
// K x Mpad packing of the [Cout, Cin*KH*KW] weight), packed bias [Coutpad], then the residual
// [Cout, Ho, Wo] if params.residual, then the slope [1] if the activation is PReLU.
class Conv2dOp : public Op {
 public:
  // kAuto: the context's "conv2d" variant override (PVN3D_CONV2D=texel|tiled) when set; else,
  // when the context autotunes, the faster shader measured for this layer and input size
  // (kernels/conv2d_tuning.h); else conv2d (texel) on CPU devices, conv2d_tiled elsewhere.
  Conv2dOp(Conv2dParams params, Conv2dVariant variant = Conv2dVariant::kAuto);
  std::string type() const override { return "conv2d"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
  double flops(const std::vector<TensorDesc>& in,
               const std::vector<TensorDesc>& out) const override;
  Conv2dVariant resolve(const OpRecorder& rec, const TensorDesc& x) const;

 private:
  // The tuner's choice for this layer over x (the context autotunes).
  Conv2dVariant tuned(const OpRecorder& rec, const TensorDesc& x) const;
  void record_texel(OpRecorder& rec, const BoundTensor& x, const BoundTensor& weight,
                    const BoundTensor& bias, const BoundTensor& residual, const BoundTensor& slope,
                    const BoundTensor& y) const;
  void record_tiled(OpRecorder& rec, const BoundTensor& x, const BoundTensor& weight,
                    const BoundTensor& bias, const BoundTensor& residual, const BoundTensor& slope,
                    const BoundTensor& y) const;

  Conv2dParams p_;
  Conv2dVariant variant_;
};

// How add_conv2d computes a convolution (the choice is made when the graph is built, so it is the
// same on every device; each algorithm then picks its shaders per device).
enum class ConvAlgorithm {
  kAuto,       // kGemm for 1x1 s1 p0 (no residual, no PReLU), kWinograd4 for 3x3 s1 d1 with at
               // least 32 input and output channels, kDirect otherwise (on lavapipe the direct
               // shader beats Winograd below 32 channels and ties at 32, bench/RESULTS.md)
  kDirect,     // Conv2dOp
  kGemm,       // GemmOp over the H*W pixels (1x1, stride 1, no padding, no residual, no PReLU)
  kWinograd2,  // Winograd F(2x2, 3x3) (3x3, stride 1, dilation 1)
  kWinograd4,  // Winograd F(4x4, 3x3)
};
inline constexpr EnumName<ConvAlgorithm> kConvAlgorithmNames[] = {
    {ConvAlgorithm::kAuto, "auto"},
    {ConvAlgorithm::kDirect, "direct"},
    {ConvAlgorithm::kGemm, "gemm"},
    {ConvAlgorithm::kWinograd2, "winograd2"},
    {ConvAlgorithm::kWinograd4, "winograd4"}};
const char* conv_algorithm_name(ConvAlgorithm a);
// Throws std::invalid_argument listing the valid names.
ConvAlgorithm parse_conv_algorithm(const std::string& name);

struct Conv2dOptions {
  // kAuto: the automatic choice, or `prefer` where that can compute the convolution.
  ConvAlgorithm algorithm = ConvAlgorithm::kAuto;
  // The "conv" variant override of ContextOptions (PVN3D_CONV), applied by graph builders that
  // have a context: used for every convolution it can compute.
  ConvAlgorithm prefer = ConvAlgorithm::kAuto;
  Conv2dVariant variant = Conv2dVariant::kAuto;  // kDirect's shader
  GemmVariant gemm = GemmVariant::kAuto;         // kGemm's and Winograd's GEMM shader
  // Winograd splits the image into bands of tile rows so that its transformed input and output
  // stay within this many bytes each (and so within one storage binding).
  size_t winograd_band_bytes = size_t{64} << 20;
};

// The algorithm add_conv2d uses for `p` under `options` (kAuto resolved, the environment read).
// Throws std::invalid_argument when an explicit algorithm cannot compute `p`.
ConvAlgorithm choose_conv_algorithm(const Conv2dParams& p, const Conv2dOptions& options);

struct Conv2dWeights {
  std::span<const float> weight;  // [Cout, Cin, KH, KW], PyTorch's layout
  std::span<const float> bias;    // [Cout], or empty
  std::span<const float> slope;   // [1] when the activation is PReLU, else empty
};

// Adds the convolution of x by `w` (constants named "<name>.weight", "<name>.bias", ...) and its
// node(s): one node "<name>" for kDirect and kGemm, nodes "<name>/..." for Winograd. `residual` is
// read when params.residual. `into`, when valid, is a declared tensor or view of the output's
// shape that the convolution writes (a slice of a concatenation); otherwise a new tensor is made.
// Returns the output. Throws GraphError when sizes do not match.
TensorId add_conv2d(Graph& g, const std::string& name, TensorId x, const Conv2dParams& params,
                    const Conv2dWeights& w, TensorId residual = {}, TensorId into = {},
                    const Conv2dOptions& options = {});

// Packs the [Cout, K] weight as K x Coutpad and the bias as Coutpad (zero padded): what the
// direct shaders and the GEMM read.
std::vector<float> pack_conv2d_bias(std::span<const float> bias, int64_t out_channels);

// The activation, applied on the host (shared by the CPU references).
float apply_activation(Activation a, float v, float slope);

// CPU reference, double accumulation. `x` is [Cin, h, w]; bias, residual and slope may be empty
// when absent. Returns [Cout, out_h, out_w].
std::vector<float> conv2d_reference(std::span<const float> x, int64_t h, int64_t w,
                                    const Conv2dParams& p, std::span<const float> weight,
                                    std::span<const float> bias,
                                    std::span<const float> residual = {},
                                    std::span<const float> slope = {});

}  // namespace pvn3d::kernels
