#include "kernels/assign_instances.h"

#include <array>
#include <limits>
#include <memory>

#include "kernels/cluster_instances.h"
#include "kernels/loop_budget.h"
#include "kernels/mean_shift.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 128;
}

std::vector<TensorDesc> AssignInstancesOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 5, "labels, xyz, centre offsets, instance table, radii");
  expect_dtype(in[0], DType::kI32, "labels");
  expect_rank(in[0], 1, "labels [N]");
  const int64_t n = in[0].shape[0];
  expect_desc(in[1], f32({3, n}), "xyz");
  expect_desc(in[2], f32({3, n}), "centre offsets");
  expect_dtype(in[4], DType::kF32, "radii");
  expect_rank(in[4], 1, "radii [classes]");
  const int64_t classes = in[4].shape[0];
  expect_desc(in[3], f32({classes * per_class_, kInstanceTableWidth}), "instance table");
  return {i32({n})};
}

void AssignInstancesOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                               const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t n, classes, per_class;
    PVN3D_PUSH_FIELDS(Push, n, classes, per_class)
  } push{static_cast<uint32_t>(in[0].desc.shape[0]), static_cast<uint32_t>(in[4].desc.shape[0]),
         static_cast<uint32_t>(per_class_)};
  expect_within_loop_budget(rec, uint64_t{push.classes} * push.per_class + 1,
                            "assign_instances over " + std::to_string(push.classes) + " x " +
                                std::to_string(push.per_class) + " instances");
  const Pipeline& pipe =
      rec.pipeline(shaders::assign_instances, SpecConstants().set(0, kLocal).set_bool(1, refine_));
  const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                       Binding::read(in[3]), Binding::read(in[4]), Binding::write(out[0])};
  rec.dispatch(pipe, b, push, grid_1d(push.n, kLocal, rec.device().limits));
}

TensorId add_assign_instances(Graph& g, const std::string& name, TensorId labels, TensorId xyz,
                              TensorId ctr_offsets, TensorId table, TensorId radii, int per_class,
                              bool refine) {
  return g.add1(name, std::make_shared<AssignInstancesOp>(per_class, refine),
                {labels, xyz, ctr_offsets, table, radii});
}

std::vector<int32_t> assign_instances_reference(
    std::span<const int32_t> labels, std::span<const float> xyz, std::span<const float> ctr_offsets,
    std::span<const float> table, std::span<const float> radii, int per_class, bool refine) {
  const int64_t n = static_cast<int64_t>(labels.size());
  const int64_t classes = static_cast<int64_t>(radii.size());
  const int64_t count = classes * per_class;
  std::vector<int32_t> out(n, -1);
  for (int64_t i = 0; i < n; ++i) {
    const int32_t l = labels[i];
    if (l < 1 || l >= classes) continue;
    float v[3];
    for (int c = 0; c < 3; ++c)
      v[c] = xyz[c * n + i] - ctr_offsets[c * n + i];
    float nearest = std::numeric_limits<float>::infinity(), own = nearest;
    int32_t nearest_m = -1, own_m = -1;
    for (int64_t m = 0; m < count; ++m) {
      const float* row = &table[m * kInstanceTableWidth];
      if (row[3] <= 0) continue;
      const float d2 = distance2_f32(v, row);
      if (d2 < nearest) {
        nearest = d2;
        nearest_m = static_cast<int32_t>(m);
      }
      if (m / per_class == l && d2 < own) {
        own = d2;
        own_m = static_cast<int32_t>(m);
      }
    }
    out[i] = own_m;
    if (refine && nearest_m >= 0) {
      const float r = 0.8f * radii[nearest_m / per_class];
      if (nearest < r * r) out[i] = nearest_m;
    }
  }
  return out;
}

}  // namespace pvn3d::kernels
