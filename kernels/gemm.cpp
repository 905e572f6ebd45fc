#include "kernels/gemm.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "kernels/gemm_tuning.h"
#include "kernels/loop_budget.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"
#include "runtime/error.h"
#include "runtime/int_math.h"
#include "runtime/variant_tuner.h"

namespace pvn3d::kernels {

namespace {

// gemm_texel: each invocation owns 8 x 8 outputs (or a smaller block); 8 x 8 invocations per
// workgroup keep one workgroup's slices of X and W (64 columns, 64 rows) hot in the cache across
// its K loop.
constexpr uint32_t kTexelLocalX = 8;
constexpr uint32_t kTexelLocalY = 8;
// gemm_tiled: fixed in the shader.
constexpr uint32_t kTiledBlock = 64;

struct TexelBlock {
  int64_t rows, cols;
};

TexelBlock texel_block(GemmVariant v) {
  switch (v) {
    case GemmVariant::kTexel8x4:
      return {8, 4};
    case GemmVariant::kTexel4x8:
      return {4, 8};
    case GemmVariant::kTexel4x4:
      return {4, 4};
    default:
      return {8, 8};
  }
}

}  // namespace

bool is_texel_variant(GemmVariant v) {
  return std::find(std::begin(kGemmTexelVariants), std::end(kGemmTexelVariants), v) !=
         std::end(kGemmTexelVariants);
}

const char* gemm_variant_name(GemmVariant v) {
  return enum_name(kGemmVariantNames, v);
}

GemmVariant parse_gemm_variant(const std::string& name) {
  return parse_enum(kGemmVariantNames, name, "GEMM variant");
}

int64_t gemm_padded_rows(int64_t m) {
  return (m + 7) / 8 * 8;
}

GemmOp::GemmOp(int64_t m, int64_t k, GemmOptions options)
    : m_(m), k_(k), mpad_(gemm_padded_rows(m)), options_(options) {
  if (m <= 0 || k <= 0)
    throw std::invalid_argument("gemm needs M, K >= 1, got M = " + std::to_string(m) +
                                ", K = " + std::to_string(k));
}

std::vector<TensorDesc> GemmOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 3, "x, packed weight, packed bias");
  const TensorDesc& x = in[0];
  expect_feature(x, "input x");
  if (x.shape.rank() < 2)
    throw std::invalid_argument("input x must be [K, N] or [K, A, B], got " + x.shape.str());
  if (x.shape[0] != k_)
    throw std::invalid_argument("input x has " + std::to_string(x.shape[0]) +
                                " channels but the weight expects K = " + std::to_string(k_) +
                                " (x is " + x.shape.str() + ")");
  expect_desc(in[1], TensorDesc{Shape{k_, mpad_}, x.dtype}, "packed weight");
  expect_desc(in[2], TensorDesc{Shape{mpad_}, x.dtype}, "packed bias");
  const int64_t n = x.shape.numel_from(1);
  checked_u32(n * std::max(k_, m_), "N x max(K, M)");
  std::vector<int64_t> dims = x.shape.dims();
  dims[0] = m_;
  return {TensorDesc{Shape(dims), x.dtype}};
}

GemmVariant GemmOp::resolve(const OpRecorder& rec, int64_t n, DType features) const {
  GemmVariant v = options_.variant;
  if (v == GemmVariant::kAuto) {
    const std::string forced = rec.variant_override("gemm");
    if (!forced.empty()) v = parse_gemm_variant(forced);
  }
  const bool x_vec4 = n % 4 == 0;
  const bool texel_ok = rec.texel_buffer_fits(feature_texel_format(features, x_vec4 ? 4 : 1),
                                              static_cast<uint64_t>(k_ * n / (x_vec4 ? 4 : 1))) &&
                        rec.texel_buffer_fits(feature_texel_format(features, 4),
                                              static_cast<uint64_t>(k_ * mpad_ / 4));
  if (v == GemmVariant::kAuto && rec.tuner() && texel_ok) v = tuned(rec, n, features);
  if (v == GemmVariant::kAuto)
    v = rec.device().is_cpu() && texel_ok ? GemmVariant::kTexel : GemmVariant::kTiled;
  if (is_texel_variant(v) && !texel_ok)
    throw GraphError("the texel GEMM cannot read x [" + std::to_string(k_) + ", " +
                     std::to_string(n) + "] as a texel buffer on this device; use the tiled one");
  return v;
}

// Candidates: every texel block, and on GPUs the shared-memory tiled GEMM as well (on lavapipe
// it runs about 10x slower than the texel GEMM, bench/RESULTS.md, so it is not timed there).
GemmVariant GemmOp::tuned(const OpRecorder& rec, int64_t n, DType features) const {
  std::vector<std::string> candidates;
  for (GemmVariant v : kGemmTexelVariants)
    candidates.emplace_back(gemm_variant_name(v));
  if (!rec.device().is_cpu()) candidates.emplace_back(gemm_variant_name(GemmVariant::kTiled));
  // fp32 shapes keep the key they had before fp16 plans existed, so earlier files stay valid.
  const std::string shape = "M=" + std::to_string(m_) + " K=" + std::to_string(k_) +
                            " N=" + std::to_string(n) +
                            (features == DType::kF16 ? std::string(" f16") : std::string());
  const int64_t columns = tuning_columns(n);
  return parse_gemm_variant(
      rec.tuner()->choose("gemm", shape, candidates, [&](const std::string& name) {
        return time_gemm_variant(rec.context(), m_, k_, columns, parse_gemm_variant(name),
                                 features);
      }));
}

void GemmOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                    const std::vector<BoundTensor>& out) const {
  const int64_t n = in[0].desc.shape.numel_from(1);
  struct Push {
    uint32_t m, n, k, mpad;
    PVN3D_PUSH_FIELDS(Push, m, n, k, mpad)
  } push{checked_u32(m_, "M"), checked_u32(n, "N"), checked_u32(k_, "K"),
         checked_u32(mpad_, "Mpad")};

  // gemm_texel: the K loop and the bias and store loops (8 + 1, 8 x (2 + 1)); gemm_tiled: per
  // 16-deep slice of K the slice loop, its staging loop (2 + 1) and its product loop (16 + 1).
  expect_within_loop_budget(
      rec, static_cast<uint64_t>(std::max<int64_t>(k_ + 40, 21 * int64_t{ceil_div(k_, 16)} + 50)),
      "gemm with K = " + std::to_string(k_));
  const DType features = in[0].desc.dtype;
  const GemmVariant variant = resolve(rec, n, features);
  if (is_texel_variant(variant)) {
    const bool x_vec4 = n % 4 == 0;
    const TexelBlock block = texel_block(variant);
    SpecConstants spec;
    spec.set(0, kTexelLocalX)
        .set(1, kTexelLocalY)
        .set_bool(2, options_.relu)
        .set_bool(3, x_vec4)
        .set_bool(4, block.rows == 8)
        .set_bool(5, block.cols == 8);
    const Pipeline& pipe = rec.pipeline(
        feature_shader(rec, features, shaders::gemm_texel, shaders::gemm_texel_fp16, "gemm"), spec);
    const Binding bindings[] = {
        Binding::texel_read(in[0], feature_texel_format(features, x_vec4 ? 4 : 1)),
        Binding::texel_read(in[1], feature_texel_format(features, 4)), Binding::read(in[2]),
        Binding::write(out[0])};
    const std::array<uint32_t, 3> groups{group_count(ceil_div(n, block.cols), kTexelLocalX),
                                         group_count(ceil_div(m_, block.rows), kTexelLocalY), 1};
    rec.dispatch(pipe, bindings, push, groups);
  } else {
    const Pipeline& pipe = rec.pipeline(
        feature_shader(rec, features, shaders::gemm_tiled, shaders::gemm_tiled_fp16, "gemm"),
        SpecConstants().set_bool(0, options_.relu));
    const Binding bindings[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                                Binding::write(out[0])};
    const std::array<uint32_t, 3> groups{group_count(n, kTiledBlock), group_count(m_, kTiledBlock),
                                         1};
    rec.dispatch(pipe, bindings, push, groups);
  }
}

double GemmOp::flops(const std::vector<TensorDesc>& in, const std::vector<TensorDesc>&) const {
  return 2.0 * static_cast<double>(m_) * static_cast<double>(k_) *
         static_cast<double>(in[0].shape.numel_from(1));
}

std::vector<float> pack_gemm_weights(std::span<const float> w, int64_t m, int64_t k) {
  const int64_t mpad = gemm_padded_rows(m);
  std::vector<float> packed(static_cast<size_t>(k * mpad), 0.0f);
  for (int64_t r = 0; r < m; ++r)
    for (int64_t c = 0; c < k; ++c)
      packed[c * mpad + r] = w[r * k + c];
  return packed;
}

TensorId add_gemm(Graph& g, const std::string& name, TensorId x, std::span<const float> w,
                  std::span<const float> bias, int64_t m, int64_t k, GemmOptions options,
                  TensorId into) {
  if (m <= 0 || k <= 0 || w.size() != static_cast<size_t>(m * k))
    throw GraphError("gemm '" + name + "': the weight has " + std::to_string(w.size()) +
                     " values, expected M x K = " + std::to_string(m) + " x " + std::to_string(k));
  if (!bias.empty() && bias.size() != static_cast<size_t>(m))
    throw GraphError("gemm '" + name + "': the bias has " + std::to_string(bias.size()) +
                     " values, expected M = " + std::to_string(m));
  const int64_t mpad = gemm_padded_rows(m);
  std::vector<float> b(static_cast<size_t>(mpad), 0.0f);
  std::copy(bias.begin(), bias.end(), b.begin());
  // Weights and bias are stored like the features they multiply.
  const DType features = g.desc(x).dtype;
  TensorId wt = g.constant(name + ".weight", Shape{k, mpad}, pack_gemm_weights(w, m, k), features);
  TensorId bt = g.constant(name + ".bias", Shape{mpad}, b, features);
  std::vector<TensorId> outputs;
  if (into.valid()) outputs.push_back(into);
  return g.add1(name, std::make_shared<GemmOp>(m, k, options), {x, wt, bt}, outputs);
}

std::vector<float> gemm_reference(std::span<const float> x, int64_t k, int64_t n,
                                  std::span<const float> w, std::span<const float> bias, int64_t m,
                                  bool relu) {
  std::vector<float> out(static_cast<size_t>(m * n));
  std::vector<double> row(static_cast<size_t>(n));
  for (int64_t r = 0; r < m; ++r) {
    std::fill(row.begin(), row.end(), bias.empty() ? 0.0 : static_cast<double>(bias[r]));
    for (int64_t c = 0; c < k; ++c) {
      const double wv = w[r * k + c];
      const float* xr = x.data() + c * n;
      for (int64_t j = 0; j < n; ++j)
        row[j] += wv * xr[j];
    }
    for (int64_t j = 0; j < n; ++j) {
      const float v = static_cast<float>(row[j]);
      out[r * n + j] = relu ? std::max(v, 0.0f) : v;
    }
  }
  return out;
}

}  // namespace pvn3d::kernels
