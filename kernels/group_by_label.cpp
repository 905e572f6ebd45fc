#include "kernels/group_by_label.h"

#include <array>
#include <memory>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 256;
// Two shared words per group plus the tile must fit the 32 KiB every device we target has.
constexpr int64_t kMaxGroups = 2048;
constexpr int64_t kMaxPoints = 49152;
}  // namespace

GroupByLabelOp::GroupByLabelOp(int64_t groups, int32_t min_label)
    : groups_(groups), min_label_(min_label) {
  if (groups < 1 || groups > kMaxGroups)
    throw std::invalid_argument("group_by_label: groups must be in 1.." +
                                std::to_string(kMaxGroups) + ", got " + std::to_string(groups));
  if (min_label < 0) throw std::invalid_argument("group_by_label: min_label must be >= 0");
}

std::vector<TensorDesc> GroupByLabelOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "labels");
  expect_dtype(in[0], DType::kI32, "labels");
  expect_rank(in[0], 1, "labels [N]");
  expect_count_fits(in[0].shape.numel(), "labels");
  const int64_t n = in[0].shape[0];
  // One workgroup: each invocation loops about N times in all, and lavapipe ends an
  // invocation's loops after 65535 iterations.
  if (n > kMaxPoints)
    throw std::invalid_argument("labels has " + std::to_string(n) + " points, more than the " +
                                std::to_string(kMaxPoints) + " group_by_label supports");
  return {i32({n}), i32({groups_ + 1}), i32({n}), i32({n})};
}

void GroupByLabelOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                            const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t n, groups;
    int32_t min_label;
    PVN3D_PUSH_FIELDS(Push, n, groups, min_label)
  } push{static_cast<uint32_t>(in[0].desc.shape[0]), static_cast<uint32_t>(groups_), min_label_};
  const Pipeline& pipe =
      rec.pipeline(shaders::group_by_label,
                   SpecConstants().set(0, kLocal).set(1, static_cast<uint32_t>(groups_)));
  const Binding b[] = {Binding::read(in[0]), Binding::write(out[0]), Binding::write(out[1]),
                       Binding::write(out[2]), Binding::write(out[3])};
  rec.dispatch(pipe, b, push, {1, 1, 1});
}

Groups add_group_by_label(Graph& g, const std::string& name, TensorId labels, int64_t groups,
                          int32_t min_label) {
  auto o = g.add(name, std::make_shared<GroupByLabelOp>(groups, min_label), {labels});
  return {o[0], o[1], o[2], o[3]};
}

GroupsReference group_by_label_reference(std::span<const int32_t> labels, int64_t groups,
                                         int32_t min_label) {
  const int64_t n = static_cast<int64_t>(labels.size());
  GroupsReference r;
  r.order.assign(n, -1);
  r.slot_of.assign(n, -1);
  r.slot_group.assign(n, -1);
  r.offsets.assign(groups + 1, 0);
  int32_t slot = 0;
  for (int64_t g = 0; g < groups; ++g) {
    r.offsets[g] = slot;
    if (g < min_label) continue;
    for (int64_t i = 0; i < n; ++i) {
      if (labels[i] != g) continue;
      r.order[slot] = static_cast<int32_t>(i);
      r.slot_of[i] = slot;
      r.slot_group[slot] = static_cast<int32_t>(g);
      ++slot;
    }
  }
  r.offsets[groups] = slot;
  return r;
}

}  // namespace pvn3d::kernels
