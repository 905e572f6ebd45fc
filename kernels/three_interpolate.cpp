#include "kernels/three_interpolate.h"

#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/loop_budget.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 128;

}  // namespace

std::vector<TensorDesc> ThreeInterpolateOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 3, "features, idx, weight");
  expect_feature(in[0], "input features");
  expect_dtype(in[1], DType::kI32, "input idx");
  expect_dtype(in[2], DType::kF32, "input weight");
  if (in[0].shape.rank() != 2)
    throw std::invalid_argument("input features must be [C, m], got " + in[0].shape.str());
  const Shape& is = in[1].shape;
  if (is.rank() != 2 || is[1] != 3)
    throw std::invalid_argument("input idx must be [n, 3], got " + is.str());
  if (in[2].shape != is)
    throw std::invalid_argument("input weight must be " + is.str() + " like idx, got " +
                                in[2].shape.str());
  const int64_t channels = in[0].shape[0], n = is[0];
  checked_u32(channels * n, "C x n");
  checked_u32(in[0].shape.numel(), "C x m");
  return {TensorDesc{Shape{channels, n}, in[0].dtype}};
}

void ThreeInterpolateOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                                const std::vector<BoundTensor>& out) const {
  const VkFormat features_format = feature_texel_format(in[0].desc.dtype, 1);
  if (!rec.texel_buffer_fits(features_format, static_cast<uint64_t>(in[0].desc.shape.numel())))
    throw std::invalid_argument("input features " + in[0].desc.str() +
                                " is larger than this device's texel buffers");
  struct Push {
    uint32_t channels, m, n;
    PVN3D_PUSH_FIELDS(Push, channels, m, n)
  } push{static_cast<uint32_t>(in[0].desc.shape[0]), static_cast<uint32_t>(in[0].desc.shape[1]),
         static_cast<uint32_t>(in[1].desc.shape[0])};
  expect_within_loop_budget(rec, push.channels + 1,
                            "three_interpolate of " + std::to_string(push.channels) + " channels");
  const Pipeline& pipe =
      rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::three_interpolate,
                                  shaders::three_interpolate_fp16, "three_interpolate"),
                   SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::texel_read(in[0], features_format), Binding::read(in[1]),
                              Binding::read(in[2]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.n, kLocal, rec.device().limits));
}

TensorId add_three_interpolate(Graph& g, const std::string& name, TensorId features, TensorId idx,
                               TensorId weight, TensorId into) {
  std::vector<TensorId> dst;
  if (into.valid()) dst.push_back(into);
  return g.add1(name, std::make_shared<ThreeInterpolateOp>(), {features, idx, weight}, dst);
}

std::vector<float> three_interpolate_reference(std::span<const float> features, int64_t channels,
                                               int64_t m, std::span<const int32_t> idx,
                                               std::span<const float> weight, int64_t n) {
  std::vector<float> out(static_cast<size_t>(channels * n));
  for (int64_t c = 0; c < channels; ++c)
    for (int64_t i = 0; i < n; ++i) {
      double v = 0;
      for (int t = 0; t < 3; ++t)
        v += static_cast<double>(weight[3 * i + t]) * features[c * m + idx[3 * i + t]];
      out[c * n + i] = static_cast<float>(v);
    }
  return out;
}

}  // namespace pvn3d::kernels
