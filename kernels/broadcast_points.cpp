#include "kernels/broadcast_points.h"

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

BroadcastPointsOp::BroadcastPointsOp(int64_t n) : n_(n) {
  if (n < 1) throw std::invalid_argument("broadcast_points needs N >= 1, got " + std::to_string(n));
}

std::vector<TensorDesc> BroadcastPointsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  expect_feature(in[0], "input");
  const Shape& s = in[0].shape;
  if (s.rank() != 2 || (s[1] != 1 && s[1] != n_))
    throw std::invalid_argument("input must be [C, 1] or [C, " + std::to_string(n_) + "], got " +
                                s.str());
  checked_u32(s[0] * n_, "C x N");
  return {TensorDesc{Shape{s[0], n_}, in[0].dtype}};
}

void BroadcastPointsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                               const std::vector<BoundTensor>& out) const {
  const bool broadcast = in[0].desc.shape[1] == 1 && n_ != 1;
  struct Push {
    uint32_t count, n;
    PVN3D_PUSH_FIELDS(Push, count, n)
  } push{static_cast<uint32_t>(out[0].desc.shape.numel()), static_cast<uint32_t>(n_)};
  const Pipeline& pipe =
      rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::broadcast_points,
                                  shaders::broadcast_points_fp16, "broadcast_points"),
                   SpecConstants().set(0, kLocal).set_bool(1, broadcast));
  const Binding bindings[] = {Binding::read(in[0]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.count, kLocal, rec.device().limits));
}

TensorId add_broadcast_points(Graph& g, const std::string& name, TensorId x, int64_t n,
                              TensorId into) {
  std::vector<TensorId> dst;
  if (into.valid()) dst.push_back(into);
  return g.add1(name, std::make_shared<BroadcastPointsOp>(n), {x}, dst);
}

std::vector<float> broadcast_points_reference(std::span<const float> x, int64_t channels,
                                              int64_t x_cols, int64_t n) {
  std::vector<float> out(static_cast<size_t>(channels * n));
  for (int64_t c = 0; c < channels; ++c)
    for (int64_t i = 0; i < n; ++i)
      out[c * n + i] = x[c * x_cols + (x_cols == 1 ? 0 : i)];
  return out;
}

}  // namespace pvn3d::kernels
