#include "kernels/conv2d.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "kernels/conv2d_tuning.h"
#include "kernels/conv2d_winograd.h"
#include "kernels/loop_budget.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"
#include "runtime/error.h"
#include "runtime/int_math.h"
#include "runtime/variant_tuner.h"

namespace pvn3d::kernels {

namespace {

// conv2d (texel): 8 output channels x 8 pixels per invocation, 8 x 8 invocations per workgroup
// (x along pixel blocks, so lavapipe's SIMD lanes read neighbouring input).
// (4 x 4 up to 16 x 16 blocks measured the same within noise on lavapipe, bench/RESULTS.md.)
constexpr int64_t kTexelPixels = 8;
constexpr int64_t kTexelChannels = 8;
constexpr uint32_t kTexelLocalX = 8;
constexpr uint32_t kTexelLocalY = 8;
// Must match MAX_WIN in shaders/conv2d.comp.
constexpr int64_t kTexelMaxWindow = 48;
// conv2d_tiled: fixed in the shader.
constexpr int64_t kTiledBlock = 64;

int activation_code(Activation a) {
  return a == Activation::kNone ? 0 : a == Activation::kRelu ? 1 : 2;
}

int64_t texel_window(const Conv2dParams& p) {
  return (kTexelPixels - 1) * p.stride_w + (p.kernel_w - 1) * p.dilation_w + 1;
}

bool gemm_applies(const Conv2dParams& p) {
  return p.kernel_h == 1 && p.kernel_w == 1 && p.stride_h == 1 && p.stride_w == 1 && p.pad_h == 0 &&
         p.pad_w == 0 && !p.residual && p.activation != Activation::kPrelu;
}

bool winograd_applies(const Conv2dParams& p) {
  return p.kernel_h == 3 && p.kernel_w == 3 && p.stride_h == 1 && p.stride_w == 1 &&
         p.dilation_h == 1 && p.dilation_w == 1;
}

bool applies(ConvAlgorithm a, const Conv2dParams& p) {
  switch (a) {
    case ConvAlgorithm::kGemm:
      return gemm_applies(p);
    case ConvAlgorithm::kWinograd2:
    case ConvAlgorithm::kWinograd4:
      return winograd_applies(p);
    default:
      return true;
  }
}

}  // namespace

Conv2dParams Conv2dParams::square(int64_t in, int64_t out, int64_t kernel, int64_t stride,
                                  int64_t pad, int64_t dilation) {
  Conv2dParams p;
  p.in_channels = in;
  p.out_channels = out;
  p.kernel_h = p.kernel_w = kernel;
  p.stride_h = p.stride_w = stride;
  p.pad_h = p.pad_w = pad;
  p.dilation_h = p.dilation_w = dilation;
  return p;
}

int64_t Conv2dParams::out_h(int64_t h) const {
  return (h + 2 * pad_h - dilation_h * (kernel_h - 1) - 1) / stride_h + 1;
}

int64_t Conv2dParams::out_w(int64_t w) const {
  return (w + 2 * pad_w - dilation_w * (kernel_w - 1) - 1) / stride_w + 1;
}

void Conv2dParams::validate() const {
  expect_positive(in_channels, "conv2d in_channels");
  expect_positive(out_channels, "conv2d out_channels");
  expect_positive(kernel_h, "conv2d kernel_h");
  expect_positive(kernel_w, "conv2d kernel_w");
  expect_positive(stride_h, "conv2d stride_h");
  expect_positive(stride_w, "conv2d stride_w");
  expect_positive(dilation_h, "conv2d dilation_h");
  expect_positive(dilation_w, "conv2d dilation_w");
  expect_non_negative(pad_h, "conv2d pad_h");
  expect_non_negative(pad_w, "conv2d pad_w");
}

std::string Conv2dParams::str() const {
  std::string s = std::to_string(in_channels) + "->" + std::to_string(out_channels) + " k" +
                  std::to_string(kernel_h) + "x" + std::to_string(kernel_w) + " s" +
                  std::to_string(stride_h) + "x" + std::to_string(stride_w) + " p" +
                  std::to_string(pad_h) + "x" + std::to_string(pad_w) + " d" +
                  std::to_string(dilation_h) + "x" + std::to_string(dilation_w);
  if (activation != Activation::kNone) s += std::string(" ") + activation_name(activation);
  if (residual) s += " +res";
  return s;
}

double Conv2dParams::direct_flops(int64_t oh, int64_t ow) const {
  return 2.0 * static_cast<double>(out_channels) * static_cast<double>(gemm_k()) *
         static_cast<double>(oh) * static_cast<double>(ow);
}

const char* activation_name(Activation a) {
  return enum_name(kActivationNames, a);
}

const char* conv2d_variant_name(Conv2dVariant v) {
  return enum_name(kConv2dVariantNames, v);
}

Conv2dVariant parse_conv2d_variant(const std::string& name) {
  return parse_enum(kConv2dVariantNames, name, "conv2d variant");
}

const char* conv_algorithm_name(ConvAlgorithm a) {
  return enum_name(kConvAlgorithmNames, a);
}

ConvAlgorithm parse_conv_algorithm(const std::string& name) {
  return parse_enum(kConvAlgorithmNames, name, "convolution algorithm");
}

ConvAlgorithm choose_conv_algorithm(const Conv2dParams& p, const Conv2dOptions& options) {
  if (options.algorithm != ConvAlgorithm::kAuto) {
    if (!applies(options.algorithm, p))
      throw std::invalid_argument(std::string("the ") + conv_algorithm_name(options.algorithm) +
                                  " algorithm cannot compute a " + p.str() + " convolution");
    return options.algorithm;
  }
  // A preference applies to every convolution it can compute; the others keep the automatic
  // choice.
  if (options.prefer != ConvAlgorithm::kAuto && applies(options.prefer, p)) return options.prefer;
  if (gemm_applies(p)) return ConvAlgorithm::kGemm;
  // Below 32 channels the transforms cost more than the multiplies they save.
  if (winograd_applies(p) && p.in_channels >= 32 && p.out_channels >= 32)
    return ConvAlgorithm::kWinograd4;
  return ConvAlgorithm::kDirect;
}

Conv2dOp::Conv2dOp(Conv2dParams params, Conv2dVariant variant) : p_(params), variant_(variant) {
  p_.validate();
}

std::vector<TensorDesc> Conv2dOp::infer(const std::vector<TensorDesc>& in) const {
  const bool prelu = p_.activation == Activation::kPrelu;
  const std::string names = std::string("x, packed weight, packed bias") +
                            (p_.residual ? ", residual" : "") + (prelu ? ", slope" : "");
  expect_input_count(in, 3 + (p_.residual ? 1 : 0) + (prelu ? 1 : 0), names.c_str());
  const TensorDesc& x = in[0];
  const std::string x_shape = "input x (f32 or f16 [" + std::to_string(p_.in_channels) + ", H, W])";
  expect_feature(x, x_shape);
  expect_rank(x, 3, x_shape);
  if (x.shape[0] != p_.in_channels)
    throw std::invalid_argument(x_shape + " has " + std::to_string(x.shape[0]) + " channels");
  const int64_t ho = p_.out_h(x.shape[1]), wo = p_.out_w(x.shape[2]);
  if (ho <= 0 || wo <= 0)
    throw std::invalid_argument("input x " + x.shape.str() + " is smaller than the " + p_.str() +
                                " kernel's extent");
  const int64_t coutpad = gemm_padded_rows(p_.out_channels);
  // Weights, bias, residual and slope are stored like x (kernels/precision.h).
  expect_desc(in[1], TensorDesc{Shape{p_.gemm_k(), coutpad}, x.dtype}, "packed weight");
  expect_desc(in[2], TensorDesc{Shape{coutpad}, x.dtype}, "packed bias");
  const TensorDesc out{Shape{p_.out_channels, ho, wo}, x.dtype};
  size_t next = 3;
  if (p_.residual) expect_desc(in[next++], out, "residual");
  if (prelu) expect_desc(in[next], TensorDesc{Shape{1}, x.dtype}, "PReLU slope");
  checked_i32(x.shape.numel(), "input elements");
  checked_i32(out.shape.numel(), "output elements");
  checked_i32(p_.gemm_k() * coutpad, "weight elements");
  return {out};
}

Conv2dVariant Conv2dOp::resolve(const OpRecorder& rec, const TensorDesc& x) const {
  Conv2dVariant v = variant_;
  if (v == Conv2dVariant::kAuto) {
    const std::string forced = rec.variant_override("conv2d");
    if (!forced.empty()) v = parse_conv2d_variant(forced);
  }
  const int64_t coutpad = gemm_padded_rows(p_.out_channels);
  const bool texel_ok = texel_window(p_) <= kTexelMaxWindow &&
                        rec.texel_buffer_fits(feature_texel_format(x.dtype, 1),
                                              static_cast<uint64_t>(x.shape.numel())) &&
                        rec.texel_buffer_fits(feature_texel_format(x.dtype, 4),
                                              static_cast<uint64_t>(p_.gemm_k() * coutpad / 4));
  if (v == Conv2dVariant::kAuto && rec.tuner() && texel_ok) v = tuned(rec, x);
  if (v == Conv2dVariant::kAuto)
    v = rec.device().is_cpu() && texel_ok ? Conv2dVariant::kTexel : Conv2dVariant::kTiled;
  if (v == Conv2dVariant::kTexel && !texel_ok)
    throw GraphError("the texel conv2d cannot run " + p_.str() + " on input " + x.shape.str() +
                     " (window wider than " + std::to_string(kTexelMaxWindow) +
                     " or input too large for a texel buffer); use the tiled one");
  return v;
}

// Candidates: both shaders on every device (on lavapipe the tiled one loses, bench/RESULTS.md,
// but timing it on a band of at most 4096 output pixels costs little, and the choice is then
// measured rather than assumed).
Conv2dVariant Conv2dOp::tuned(const OpRecorder& rec, const TensorDesc& x) const {
  const std::vector<std::string> candidates = {conv2d_variant_name(Conv2dVariant::kTexel),
                                               conv2d_variant_name(Conv2dVariant::kTiled)};
  const int64_t h = x.shape[1], w = x.shape[2];
  // fp32 shapes keep a key without a dtype, like the GEMM's.
  const std::string shape = p_.str() + " in " + std::to_string(h) + "x" + std::to_string(w) +
                            (x.dtype == DType::kF16 ? std::string(" f16") : std::string());
  const int64_t rows = conv2d_tuning_rows(p_, h, w);
  return parse_conv2d_variant(
      rec.tuner()->choose("conv2d", shape, candidates, [&](const std::string& name) {
        return time_conv2d_variant(rec.context(), p_, rows, w, parse_conv2d_variant(name), x.dtype);
      }));
}

namespace {

// The texel variant (shaders/conv2d.comp): each invocation computes kTexelPixels pixels of one row
// for kTexelChannels output channels, reading the input and the weights as texel buffers.
struct Conv2dTexelPush {
  int32_t cin, h, w, cout, ho, wo, pad_h, pad_w;
  int32_t coutpad4;  // Coutpad / 4: rgba32f weight texels per tap
  int32_t blocks_x;  // ceil(Wo / kTexelPixels)
  int32_t count;     // Ho * blocks_x invocations along x
  PVN3D_PUSH_FIELDS(Conv2dTexelPush, cin, h, w, cout, ho, wo, pad_h, pad_w, coutpad4, blocks_x,
                    count)
};

// The tiled variant (shaders/conv2d_tiled.comp): an implicit GEMM in 64 x 64 shared-memory tiles.
struct Conv2dTiledPush {
  int32_t cin, h, w, cout, ho, wo, pad_h, pad_w;
  int32_t coutpad;  // rows of the packed weight
  int32_t k;        // Cin * KH * KW
  int32_t n;        // Ho * Wo
  PVN3D_PUSH_FIELDS(Conv2dTiledPush, cin, h, w, cout, ho, wo, pad_h, pad_w, coutpad, k, n)
};

// The members both variants share, in their order.
template <typename Push>
Push conv2d_push(const Conv2dParams& p, const Shape& xs, const Shape& ys) {
  Push push{};
  push.cin = checked_i32(p.in_channels, "Cin");
  push.h = checked_i32(xs[1], "H");
  push.w = checked_i32(xs[2], "W");
  push.cout = checked_i32(p.out_channels, "Cout");
  push.ho = checked_i32(ys[1], "Ho");
  push.wo = checked_i32(ys[2], "Wo");
  push.pad_h = checked_i32(p.pad_h, "pad_h");
  push.pad_w = checked_i32(p.pad_w, "pad_w");
  return push;
}

}  // namespace

void Conv2dOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                      const std::vector<BoundTensor>& out) const {
  // Absent residual and slope bindings are filled with the bias: the shader declares them but
  // reads them only when RESIDUAL / ACT say so.
  size_t next = 3;
  const BoundTensor& residual = p_.residual ? in[next++] : in[2];
  const BoundTensor& slope = p_.activation == Activation::kPrelu ? in[next] : in[2];
  // conv2d: the Cin loop (every other loop unrolled); conv2d_tiled: as gemm_tiled over
  // K = Cin KH KW.
  expect_within_loop_budget(
      rec, static_cast<uint64_t>(std::max(p_.in_channels + 1, 21 * (p_.gemm_k() + 15) / 16 + 50)),
      "conv2d with Cin = " + std::to_string(p_.in_channels));
  if (resolve(rec, in[0].desc) == Conv2dVariant::kTexel)
    record_texel(rec, in[0], in[1], in[2], residual, slope, out[0]);
  else
    record_tiled(rec, in[0], in[1], in[2], residual, slope, out[0]);
}

void Conv2dOp::record_texel(OpRecorder& rec, const BoundTensor& x, const BoundTensor& weight,
                            const BoundTensor& bias, const BoundTensor& residual,
                            const BoundTensor& slope, const BoundTensor& y) const {
  const Shape& xs = x.desc.shape;
  const Shape& ys = y.desc.shape;
  // Rows of whole rgba32f texels let the window be read 4 floats per fetch.
  const bool x_vec4 = xs[2] % 4 == 0;
  auto push = conv2d_push<Conv2dTexelPush>(p_, xs, ys);
  const int64_t blocks_x = ceil_div(ys[2], kTexelPixels);
  push.coutpad4 = checked_i32(gemm_padded_rows(p_.out_channels) / 4, "Coutpad / 4");
  push.blocks_x = checked_i32(blocks_x, "pixel blocks");
  push.count = checked_i32(ys[1] * blocks_x, "invocations");
  SpecConstants spec;
  spec.set(0, kTexelLocalX)
      .set(1, kTexelLocalY)
      .set_int(2, static_cast<int32_t>(p_.kernel_h))
      .set_int(3, static_cast<int32_t>(p_.kernel_w))
      .set_int(4, static_cast<int32_t>(p_.stride_h))
      .set_int(5, static_cast<int32_t>(p_.stride_w))
      .set_int(6, static_cast<int32_t>(p_.dilation_h))
      .set_int(7, static_cast<int32_t>(p_.dilation_w))
      .set_int(8, activation_code(p_.activation))
      .set_bool(9, p_.residual)
      .set_int(10, static_cast<int32_t>(kTexelChannels))
      .set_int(11, static_cast<int32_t>(kTexelPixels))
      .set_bool(12, x_vec4)
      .set_int(13, static_cast<int32_t>((4 - p_.pad_w % 4) % 4));
  const DType features = x.desc.dtype;
  const Pipeline& pipe = rec.pipeline(
      feature_shader(rec, features, shaders::conv2d, shaders::conv2d_fp16, "conv2d"), spec);
  const Binding bindings[] = {
      Binding::texel_read(x, feature_texel_format(features, x_vec4 ? 4 : 1)),
      Binding::texel_read(weight, feature_texel_format(features, 4)),
      Binding::read(bias),
      Binding::read(residual),
      Binding::read(slope),
      Binding::write(y)};
  const std::array<uint32_t, 3> groups{
      group_count(push.count, kTexelLocalX),
      group_count(ceil_div(p_.out_channels, kTexelChannels), kTexelLocalY), 1};
  rec.dispatch(pipe, bindings, push, groups);
}

void Conv2dOp::record_tiled(OpRecorder& rec, const BoundTensor& x, const BoundTensor& weight,
                            const BoundTensor& bias, const BoundTensor& residual,
                            const BoundTensor& slope, const BoundTensor& y) const {
  const Shape& ys = y.desc.shape;
  auto push = conv2d_push<Conv2dTiledPush>(p_, x.desc.shape, ys);
  push.coutpad = checked_i32(gemm_padded_rows(p_.out_channels), "Coutpad");
  push.k = checked_i32(p_.gemm_k(), "K");
  push.n = checked_i32(ys[1] * ys[2], "N");
  SpecConstants spec;
  spec.set_int(0, static_cast<int32_t>(p_.kernel_h))
      .set_int(1, static_cast<int32_t>(p_.kernel_w))
      .set_int(2, static_cast<int32_t>(p_.stride_h))
      .set_int(3, static_cast<int32_t>(p_.stride_w))
      .set_int(4, static_cast<int32_t>(p_.dilation_h))
      .set_int(5, static_cast<int32_t>(p_.dilation_w))
      .set_int(6, activation_code(p_.activation))
      .set_bool(7, p_.residual);
  const Pipeline& pipe = rec.pipeline(feature_shader(rec, x.desc.dtype, shaders::conv2d_tiled,
                                                     shaders::conv2d_tiled_fp16, "conv2d"),
                                      spec);
  const Binding bindings[] = {Binding::read(x),        Binding::read(weight), Binding::read(bias),
                              Binding::read(residual), Binding::read(slope),  Binding::write(y)};
  const std::array<uint32_t, 3> groups{group_count(push.n, kTiledBlock),
                                       group_count(p_.out_channels, kTiledBlock), 1};
  rec.dispatch(pipe, bindings, push, groups);
}

double Conv2dOp::flops(const std::vector<TensorDesc>&, const std::vector<TensorDesc>& out) const {
  return p_.direct_flops(out[0].shape[1], out[0].shape[2]);
}

std::vector<float> pack_conv2d_bias(std::span<const float> bias, int64_t out_channels) {
  std::vector<float> b(static_cast<size_t>(gemm_padded_rows(out_channels)), 0.0f);
  std::copy(bias.begin(), bias.end(), b.begin());
  return b;
}

TensorId add_conv2d(Graph& g, const std::string& name, TensorId x, const Conv2dParams& p,
                    const Conv2dWeights& w, TensorId residual, TensorId into,
                    const Conv2dOptions& options) {
  const std::string where = "conv2d '" + name + "': ";
  ConvAlgorithm algorithm;
  try {
    p.validate();
    algorithm = choose_conv_algorithm(p, options);
  } catch (const std::invalid_argument& e) {
    throw GraphError(where + e.what());
  }
  const int64_t k = p.gemm_k();
  if (w.weight.size() != static_cast<size_t>(p.out_channels * k))
    throw GraphError(where + "the weight has " + std::to_string(w.weight.size()) +
                     " values, expected " + std::to_string(p.out_channels) + " x " +
                     std::to_string(k));
  if (!w.bias.empty() && w.bias.size() != static_cast<size_t>(p.out_channels))
    throw GraphError(where + "the bias has " + std::to_string(w.bias.size()) +
                     " values, expected " + std::to_string(p.out_channels));
  if ((p.activation == Activation::kPrelu) != (w.slope.size() == 1))
    throw GraphError(where + "a PReLU needs exactly one slope, other activations none (got " +
                     std::to_string(w.slope.size()) + ")");
  if (p.residual != residual.valid())
    throw GraphError(where + (p.residual ? "params.residual is set but no residual was given"
                                         : "a residual was given but params.residual is not set"));

  if (algorithm == ConvAlgorithm::kWinograd2 || algorithm == ConvAlgorithm::kWinograd4)
    return add_conv2d_winograd(g, name, x, p, w, residual, into,
                               {.tile = algorithm == ConvAlgorithm::kWinograd2 ? 2 : 4,
                                .gemm = options.gemm,
                                .band_bytes = options.winograd_band_bytes});

  const int64_t coutpad = gemm_padded_rows(p.out_channels);
  const DType features = g.desc(x).dtype;
  TensorId wt = g.constant(name + ".weight", Shape{k, coutpad},
                           pack_gemm_weights(w.weight, p.out_channels, k), features);
  TensorId bt = g.constant(name + ".bias", Shape{coutpad}, pack_conv2d_bias(w.bias, p.out_channels),
                           features);
  std::vector<TensorId> into_list;
  if (into.valid()) into_list.push_back(into);
  if (algorithm == ConvAlgorithm::kGemm) {
    const GemmOptions go{.relu = p.activation == Activation::kRelu, .variant = options.gemm};
    return g.add1(name, std::make_shared<GemmOp>(p.out_channels, k, go), {x, wt, bt}, into_list);
  }
  std::vector<TensorId> inputs = {x, wt, bt};
  if (p.residual) inputs.push_back(residual);
  if (p.activation == Activation::kPrelu)
    inputs.push_back(g.constant(name + ".slope", Shape{1}, w.slope, features));
  return g.add1(name, std::make_shared<Conv2dOp>(p, options.variant), inputs, into_list);
}

float apply_activation(Activation a, float v, float slope) {
  switch (a) {
    case Activation::kNone:
      return v;
    case Activation::kRelu:
      return std::max(v, 0.0f);
    case Activation::kPrelu:
      return v > 0 ? v : slope * v;
  }
  return v;
}

std::vector<float> conv2d_reference(std::span<const float> x, int64_t h, int64_t w,
                                    const Conv2dParams& p, std::span<const float> weight,
                                    std::span<const float> bias, std::span<const float> residual,
                                    std::span<const float> slope) {
  const int64_t ho = p.out_h(h), wo = p.out_w(w);
  const int64_t taps = p.kernel_h * p.kernel_w;
  std::vector<float> out(static_cast<size_t>(p.out_channels * ho * wo));
  std::vector<double> acc(static_cast<size_t>(ho * wo));
  for (int64_t co = 0; co < p.out_channels; ++co) {
    std::fill(acc.begin(), acc.end(), bias.empty() ? 0.0 : static_cast<double>(bias[co]));
    for (int64_t ci = 0; ci < p.in_channels; ++ci) {
      const float* plane = x.data() + ci * h * w;
      for (int64_t ky = 0; ky < p.kernel_h; ++ky) {
        for (int64_t kx = 0; kx < p.kernel_w; ++kx) {
          const double wv = weight[(co * p.in_channels + ci) * taps + ky * p.kernel_w + kx];
          for (int64_t oy = 0; oy < ho; ++oy) {
            const int64_t iy = oy * p.stride_h - p.pad_h + ky * p.dilation_h;
            if (iy < 0 || iy >= h) continue;
            for (int64_t ox = 0; ox < wo; ++ox) {
              const int64_t ix = ox * p.stride_w - p.pad_w + kx * p.dilation_w;
              if (ix < 0 || ix >= w) continue;
              acc[oy * wo + ox] += wv * plane[iy * w + ix];
            }
          }
        }
      }
    }
    const float s = slope.empty() ? 0.0f : slope[0];
    for (int64_t i = 0; i < ho * wo; ++i) {
      double v = acc[i];
      if (!residual.empty()) v += residual[co * ho * wo + i];
      out[co * ho * wo + i] = apply_activation(p.activation, static_cast<float>(v), s);
    }
  }
  return out;
}

}  // namespace pvn3d::kernels
