#include "kernels/reduce_max_groups.h"

#include <algorithm>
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

std::vector<TensorDesc> ReduceMaxGroupsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  expect_feature(in[0], "input");
  const Shape& s = in[0].shape;
  if (s.rank() != 3)
    throw std::invalid_argument("input must be [C, npoint, nsample], got " + s.str());
  checked_u32(s.numel(), "input size");
  return {TensorDesc{Shape{s[0], s[1]}, in[0].dtype}};
}

void ReduceMaxGroupsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                               const std::vector<BoundTensor>& out) const {
  const Shape& s = in[0].desc.shape;
  struct Push {
    uint32_t groups, nsample;
    PVN3D_PUSH_FIELDS(Push, groups, nsample)
  } push{static_cast<uint32_t>(s[0] * s[1]), static_cast<uint32_t>(s[2])};
  expect_within_loop_budget(rec, push.nsample + 1,
                            "reduce_max_groups over " + std::to_string(push.nsample) + " samples");
  const Pipeline& pipe =
      rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::reduce_max_groups,
                                  shaders::reduce_max_groups_fp16, "reduce_max_groups"),
                   SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::read(in[0]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.groups, kLocal, rec.device().limits));
}

TensorId add_reduce_max_groups(Graph& g, const std::string& name, TensorId x, TensorId into) {
  std::vector<TensorId> dst;
  if (into.valid()) dst.push_back(into);
  return g.add1(name, std::make_shared<ReduceMaxGroupsOp>(), {x}, dst);
}

std::vector<float> reduce_max_groups_reference(std::span<const float> x, int64_t groups,
                                               int64_t nsample) {
  std::vector<float> out(static_cast<size_t>(groups));
  for (int64_t g = 0; g < groups; ++g)
    out[g] = *std::max_element(x.begin() + g * nsample, x.begin() + (g + 1) * nsample);
  return out;
}

}  // namespace pvn3d::kernels
