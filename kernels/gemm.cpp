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
// gemm_subgroup: a workgroup computes 8 rows x 64 invocations x 8 columns (fixed in the shader).
constexpr uint32_t kSubgroupLocal = 64;
constexpr uint32_t kSubgroupRows = 8;
constexpr uint32_t kSubgroupColumns = 8;
// gemm_coopmat: a tile is 2 x 2 matrices, one per subgroup.
constexpr uint32_t kCoopMatSubgroups = 4;

// Shared memory of gemm_coopmat for a shape: the fp16 A and B slices and the fp32 C tile.
uint64_t coopmat_shared_bytes(const CoopMatShape& s) {
  return 2ull * s.k * (2 * s.m + 2 * s.n) + 4ull * (2 * s.m) * (2 * s.n);
}

bool fp16_fp32_subgroup_shape(const CoopMatShape& s) {
  return s.scope == VK_SCOPE_SUBGROUP_NV && s.a == VK_COMPONENT_TYPE_FLOAT16_NV &&
         s.b == VK_COMPONENT_TYPE_FLOAT16_NV && s.c == VK_COMPONENT_TYPE_FLOAT32_NV &&
         s.d == VK_COMPONENT_TYPE_FLOAT32_NV && s.m > 0 && s.n > 0 && s.k > 0;
}

std::string hex(uint32_t v) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  do {
    out.insert(out.begin(), digits[v % 16]);
    v /= 16;
  } while (v != 0);
  return "0x" + out;
}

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

uint32_t gemm_coopmat_workgroup(const DeviceInfo& device) {
  const uint64_t wanted =
      uint64_t{kCoopMatSubgroups} * std::max<uint32_t>(device.limits.subgroup_size, 1);
  const uint64_t limit = std::min(device.limits.max_compute_workgroup_invocations,
                                  device.limits.max_compute_workgroup_size[0]);
  // Fewer subgroups than 4 still compute every matrix (the shader takes them in passes).
  return static_cast<uint32_t>(
      wanted <= limit ? wanted : std::max<uint32_t>(device.limits.subgroup_size, 1));
}

std::optional<CoopMatShape> gemm_coopmat_shape(const DeviceInfo& device) {
  auto fits = [&](const CoopMatShape& s) {
    // Dimensions in multiples of 8 keep every matrix load and store of the shader 16-byte aligned.
    return fp16_fp32_subgroup_shape(s) && s.m % 8 == 0 && s.n % 8 == 0 && s.k % 8 == 0 &&
           coopmat_shared_bytes(s) <= device.limits.max_compute_shared_memory_size &&
           device.limits.subgroup_size <= std::min(device.limits.max_compute_workgroup_invocations,
                                                   device.limits.max_compute_workgroup_size[0]);
  };
  for (const std::array<uint32_t, 3> preferred :
       {std::array<uint32_t, 3>{16, 16, 16}, std::array<uint32_t, 3>{16, 8, 16}})
    for (const CoopMatShape& s : device.coopmat_shapes)
      if (s.m == preferred[0] && s.n == preferred[1] && s.k == preferred[2] && fits(s)) return s;
  for (const CoopMatShape& s : device.coopmat_shapes)
    if (fits(s)) return s;
  return std::nullopt;
}

std::string gemm_variant_unavailable(GemmVariant variant, const DeviceInfo& device,
                                     bool allow_fp16_operands) {
  const std::string named = std::string("GEMM variant '") + gemm_variant_name(variant) + "'";
  const std::string on = " on device '" + device.name + "'";
  if (variant == GemmVariant::kSubgroup) {
    if (!device.has_subgroup_ops(kGemmSubgroupOps))
      return named + " needs the subgroup basic and shuffle operations in compute shaders, which" +
             " are not offered" + on + " (subgroup size " +
             std::to_string(device.limits.subgroup_size) + ", compute ops " +
             hex(device.limits.subgroup_compute_ops) + ")";
  } else if (variant == GemmVariant::kCoopMat) {
    if (!allow_fp16_operands)
      return named + " rounds X and W to fp16, which this GEMM's precision does not allow " +
             "(GemmOptions::allow_fp16_operands is off)";
    if (!device.features.cooperative_matrix_nv)
      return named + " needs VK_NV_cooperative_matrix for compute shaders, which is not offered" +
             on;
    if (!device.features.shader_float16)
      return named + " needs the shaderFloat16 feature, which is not offered" + on;
    if (!device.features.vulkan_memory_model || !device.features.vulkan_memory_model_device_scope)
      return named + " needs the vulkanMemoryModel and vulkanMemoryModelDeviceScope features, " +
             "which are not both offered" + on;
    if (!device.has_subgroup_ops(VK_SUBGROUP_FEATURE_BASIC_BIT))
      return named + " needs the subgroup basic operations in compute shaders, which are not " +
             "offered" + on;
    if (!gemm_coopmat_shape(device)) {
      std::string listed;
      for (const CoopMatShape& s : device.coopmat_shapes)
        listed += (listed.empty() ? "" : ", ") + s.str();
      return named + " needs an fp16 x fp16 + fp32 -> fp32 subgroup cooperative-matrix shape " +
             "that fits the device's shared memory; device '" + device.name + "' lists " +
             (listed.empty() ? std::string("none") : listed);
    }
  }
  return {};
}

std::vector<GemmVariant> gemm_tuning_candidates(const DeviceInfo& device, bool texel_ok,
                                                bool allow_fp16_operands) {
  std::vector<GemmVariant> candidates;
  if (texel_ok) candidates.assign(std::begin(kGemmTexelVariants), std::end(kGemmTexelVariants));
  if (device.is_cpu()) return candidates;
  candidates.push_back(GemmVariant::kTiled);
  for (GemmVariant v : {GemmVariant::kSubgroup, GemmVariant::kCoopMat})
    if (gemm_variant_unavailable(v, device, allow_fp16_operands).empty()) candidates.push_back(v);
  return candidates;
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
  if (v == GemmVariant::kAuto && rec.tuner()) v = tuned(rec, n, features, texel_ok);
  if (v == GemmVariant::kAuto)
    v = rec.device().is_cpu() && texel_ok ? GemmVariant::kTexel : GemmVariant::kTiled;
  if (is_texel_variant(v) && !texel_ok)
    throw GraphError("the texel GEMM cannot read x [" + std::to_string(k_) + ", " +
                     std::to_string(n) + "] as a texel buffer on this device; use the tiled one");
  const std::string missing = gemm_variant_unavailable(v, rec.device(), fp16_operands(features));
  if (!missing.empty()) throw GraphError(missing);
  return v;
}

// Candidates: gemm_tuning_candidates(); a single one is used without timing.
GemmVariant GemmOp::tuned(const OpRecorder& rec, int64_t n, DType features, bool texel_ok) const {
  const std::vector<GemmVariant> variants =
      gemm_tuning_candidates(rec.device(), texel_ok, fp16_operands(features));
  if (variants.empty()) return GemmVariant::kAuto;
  if (variants.size() == 1) return variants.front();
  std::vector<std::string> candidates;
  for (GemmVariant v : variants)
    candidates.emplace_back(gemm_variant_name(v));
  // f16 features or fp16 operands widen the candidate set: such plans have their own choice
  // (fp32 shapes keep the key they had before, so earlier files stay valid).
  const std::string shape = "M=" + std::to_string(m_) + " K=" + std::to_string(k_) +
                            " N=" + std::to_string(n) +
                            (features == DType::kF16        ? " f16"
                             : options_.allow_fp16_operands ? " fp16"
                                                            : "");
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

  const DType features = in[0].desc.dtype;
  const GemmVariant variant = resolve(rec, n, features);
  expect_within_loop_budget(
      rec, loop_worst_case(rec, variant),
      std::string("gemm_") + gemm_variant_name(variant) + " with K = " + std::to_string(k_));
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
  } else if (variant == GemmVariant::kSubgroup) {
    const Pipeline& pipe = rec.pipeline(
        feature_shader(rec, features, shaders::gemm_subgroup, shaders::gemm_subgroup_fp16, "gemm"),
        SpecConstants().set_bool(0, options_.relu));
    const Binding bindings[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                                Binding::write(out[0])};
    const std::array<uint32_t, 3> groups{
        group_count(ceil_div(n, int64_t{kSubgroupColumns}), kSubgroupLocal),
        group_count(m_, kSubgroupRows), 1};
    rec.dispatch(pipe, bindings, push, groups);
  } else if (variant == GemmVariant::kCoopMat) {
    const CoopMatShape shape = *gemm_coopmat_shape(rec.device());  // resolve() checked it
    SpecConstants spec;
    spec.set(0, gemm_coopmat_workgroup(rec.device()))
        .set_bool(1, options_.relu)
        .set(2, shape.m)
        .set(3, shape.n)
        .set(4, shape.k);
    const Pipeline& pipe = rec.pipeline(
        feature_shader(rec, features, shaders::gemm_coopmat, shaders::gemm_coopmat_fp16, "gemm"),
        spec);
    const Binding bindings[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                                Binding::write(out[0])};
    const std::array<uint32_t, 3> groups{group_count(n, int64_t{2} * shape.n),
                                         group_count(m_, int64_t{2} * shape.m), 1};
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

// Loop runs per SIMD group and dispatch, counted as docs/developing.md "The loop budget" says.
uint64_t GemmOp::loop_worst_case(const OpRecorder& rec, GemmVariant variant) const {
  const uint64_t k = static_cast<uint64_t>(k_);
  switch (variant) {
    case GemmVariant::kTiled:  // per 16-deep slice: the slice loop, staging (2 + 1), product (17)
      return 21 * ceil_div(k, uint64_t{16}) + 50;
    case GemmVariant::kSubgroup:  // both K loops run (gemm_subgroup.comp): 3K + 1 and K + 1
      return 4 * k + 10;
    case GemmVariant::kCoopMat: {  // only on GPUs, which have no loop budget; counted anyway
      const CoopMatShape s = *gemm_coopmat_shape(rec.device());
      const uint64_t wg = gemm_coopmat_workgroup(rec.device());
      const uint64_t subgroups =
          std::max<uint64_t>(wg / std::max<uint32_t>(rec.device().limits.subgroup_size, 1), 1);
      const uint64_t passes = ceil_div(uint64_t{kCoopMatSubgroups}, subgroups);
      const uint64_t slices = ceil_div(k, uint64_t{s.k});
      const uint64_t staging =
          ceil_div(uint64_t{2} * s.m * s.k, wg) + 1 + ceil_div(uint64_t{2} * s.n * s.k, wg) + 1;
      return passes + 1 + passes * (slices + 1 + slices * staging) +
             ceil_div(uint64_t{4} * s.m * s.n, wg) + 1;
    }
    default:  // gemm_texel: the K loop and the bias and store loops (8 + 1, 8 x (2 + 1))
      return k + 40;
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
