#include "kernels/gather_points.h"

#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 128;

}  // namespace

std::vector<TensorDesc> GatherPointsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "x, idx");
  const TensorDesc& x = in[0];
  const TensorDesc& idx = in[1];
  if (!is_float(x.dtype) || x.shape.rank() < 2)
    throw std::invalid_argument("input x must be f32 or f16 [C, P] or [C, H, W], got " + x.str());
  if (idx.dtype != DType::kI32 || idx.shape.rank() != 1)
    throw std::invalid_argument("input idx must be i32 [N], got " + idx.str());
  if (x.shape.numel() > INT32_MAX || x.shape[0] * idx.shape[0] > INT32_MAX)
    throw std::invalid_argument("more than 2^31 elements");
  return {TensorDesc{Shape{x.shape[0], idx.shape[0]}, x.dtype}};
}

void GatherPointsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                            const std::vector<BoundTensor>& out) const {
  struct Push {
    int32_t p, n;
    PVN3D_PUSH_FIELDS(Push, p, n)
  } push{static_cast<int32_t>(in[0].desc.shape.numel_from(1)),
         static_cast<int32_t>(in[1].desc.shape[0])};
  const Pipeline& pipe = rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::gather_points,
                                                     shaders::gather_points_fp16, "gather_points"),
                                      SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[0])};
  const int64_t channels = in[0].desc.shape[0];
  if (channels > rec.device().limits.max_compute_workgroup_count[1])
    throw std::invalid_argument(std::to_string(channels) + " channels are more workgroups than " +
                                "the device allows in y");
  const uint32_t groups_x = static_cast<uint32_t>((push.n + kLocal - 1) / kLocal);
  if (groups_x > rec.device().limits.max_compute_workgroup_count[0])
    throw std::invalid_argument(std::to_string(push.n) + " points are too many workgroups in x");
  rec.dispatch(pipe, bindings, push, {groups_x, static_cast<uint32_t>(channels), 1});
}

TensorId add_gather_points(Graph& g, const std::string& name, TensorId x, TensorId idx) {
  return g.add1(name, std::make_shared<GatherPointsOp>(), {x, idx});
}

std::vector<float> gather_points_reference(std::span<const float> x, int64_t c, int64_t p,
                                           std::span<const int32_t> idx) {
  const int64_t n = static_cast<int64_t>(idx.size());
  std::vector<float> out(static_cast<size_t>(c * n), 0.0f);
  for (int64_t ch = 0; ch < c; ++ch)
    for (int64_t j = 0; j < n; ++j)
      if (idx[j] >= 0 && idx[j] < p) out[ch * n + j] = x[ch * p + idx[j]];
  return out;
}

}  // namespace pvn3d::kernels
