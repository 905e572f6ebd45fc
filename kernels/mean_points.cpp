#include "kernels/mean_points.h"

#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/loop_budget.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

// One workgroup per channel; a power of two for the tree.
constexpr uint32_t kLocal = 64;

}  // namespace

std::vector<TensorDesc> MeanPointsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  expect_feature(in[0], "input");
  if (in[0].shape.rank() != 2)
    throw std::invalid_argument("input must be [C, N], got " + in[0].shape.str());
  checked_u32(in[0].shape.numel(), "C x N");
  return {TensorDesc{Shape{in[0].shape[0], 1}, in[0].dtype}};
}

void MeanPointsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                          const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t channels, n;
    PVN3D_PUSH_FIELDS(Push, channels, n)
  } push{static_cast<uint32_t>(in[0].desc.shape[0]), static_cast<uint32_t>(in[0].desc.shape[1])};
  expect_within_loop_budget(rec, push.n / kLocal + 10,
                            "mean_points over " + std::to_string(push.n) + " points");
  const Pipeline& pipe = rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::mean_points,
                                                     shaders::mean_points_fp16, "mean_points"),
                                      SpecConstants().set(0, kLocal).set(1, kLocal));
  const Binding bindings[] = {Binding::read(in[0]), Binding::write(out[0])};
  // grid_1d with one "item" per workgroup: channels workgroups, spilling into y if needed.
  rec.dispatch(pipe, bindings, push, grid_1d(push.channels, 1, rec.device().limits));
}

TensorId add_mean_points(Graph& g, const std::string& name, TensorId x) {
  return g.add1(name, std::make_shared<MeanPointsOp>(), {x});
}

std::vector<float> mean_points_reference(std::span<const float> x, int64_t channels, int64_t n) {
  std::vector<float> out(static_cast<size_t>(channels));
  for (int64_t c = 0; c < channels; ++c) {
    double s = 0;
    for (int64_t i = 0; i < n; ++i)
      s += x[c * n + i];
    out[c] = static_cast<float>(s / static_cast<double>(n));
  }
  return out;
}

}  // namespace pvn3d::kernels
