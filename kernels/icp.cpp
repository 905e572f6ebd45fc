#include "kernels/icp.h"

#include <array>
#include <memory>

#include "kernels/loop_budget.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 64;
// icp_nearest loops over the class's model points; lavapipe ends an invocation's loops after
// 65535 iterations in all.
constexpr int64_t kMaxModelPoints = 60000;
}  // namespace

IcpCorrespondOp::IcpCorrespondOp(int per_class) : per_class_(per_class) {
  if (per_class < 1) throw std::invalid_argument("icp_correspond: per_class must be >= 1");
}

std::vector<TensorDesc> IcpCorrespondOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 5, "points, offsets, poses, model, counts");
  expect_dtype(in[0], DType::kF32, "points");
  if (in[0].shape.rank() != 2 || in[0].shape[1] != 4)
    throw std::invalid_argument("points must be [N, 4], got " + in[0].str());
  const int64_t n = in[0].shape[0];
  expect_dtype(in[1], DType::kI32, "offsets");
  expect_rank(in[1], 1, "offsets [S + 1]");
  const int64_t s = in[1].shape[0] - 1;
  if (s < 1) throw std::invalid_argument("offsets must have at least 2 entries");
  expect_desc(in[2], f32({s, kIcpPoseWords}), "poses");
  expect_dtype(in[3], DType::kF32, "model");
  if (in[3].shape.rank() != 3 || in[3].shape[2] != 4)
    throw std::invalid_argument("model must be [classes, M, 4], got " + in[3].str());
  if (in[3].shape[1] > kMaxModelPoints)
    throw std::invalid_argument("more than " + std::to_string(kMaxModelPoints) +
                                " model points per class");
  const int64_t classes = in[3].shape[0];
  expect_desc(in[4], i32({classes}), "counts");
  if ((s + per_class_ - 1) / per_class_ > classes)
    throw std::invalid_argument(std::to_string(s) + " instances of " + std::to_string(per_class_) +
                                " per class need more than the " + std::to_string(classes) +
                                " classes of the model points");
  return {f32({s, kIcpSumWords}), i32({n})};
}

void IcpCorrespondOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                             const std::vector<BoundTensor>& out) const {
  struct Push {
    uint32_t n, instances, per_class, model_stride;
    PVN3D_PUSH_FIELDS(Push, n, instances, per_class, model_stride)
  } push{static_cast<uint32_t>(in[0].desc.shape[0]), static_cast<uint32_t>(in[1].desc.shape[0] - 1),
         static_cast<uint32_t>(per_class_), static_cast<uint32_t>(in[3].desc.shape[1])};
  // icp_nearest: the instance search and the model loop (at most kMaxModelPoints); icp_sums: per
  // slot of one instance (up to N / 64 per invocation) its loop run and the 3 + 3 x 3 of the
  // sums, then the 16-word loops and the reduction.
  expect_within_loop_budget(
      rec, std::max<uint64_t>(push.model_stride + 40, 17 * (push.n / kLocal + 1) + 400),
      "icp_correspond over " + std::to_string(push.n) + " points");
  const SpecConstants spec = SpecConstants().set(0, kLocal);
  const Binding nearest[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(in[2]),
                             Binding::read(in[3]), Binding::read(in[4]), Binding::write(out[1])};
  rec.dispatch(rec.pipeline(shaders::icp_nearest, spec), nearest, push,
               grid_1d(push.n, kLocal, rec.device().limits));
  const Binding sums[] = {Binding::read(in[0]), Binding::read(in[1]),  Binding::read(in[2]),
                          Binding::read(in[3]), Binding::read(out[1]), Binding::write(out[0])};
  rec.dispatch(rec.pipeline(shaders::icp_sums, spec), sums, push, {push.instances, 1, 1});
}

IcpTensors add_icp_correspond(Graph& g, const std::string& name, TensorId points, TensorId offsets,
                              TensorId poses, TensorId model, TensorId counts, int per_class) {
  auto o = g.add(name, std::make_shared<IcpCorrespondOp>(per_class),
                 {points, offsets, poses, model, counts});
  return {o[0], o[1]};
}

IcpReference icp_correspond_reference(std::span<const float> points,
                                      std::span<const int32_t> offsets,
                                      std::span<const float> poses, std::span<const float> model,
                                      std::span<const int32_t> counts, int per_class) {
  const int64_t n = static_cast<int64_t>(points.size() / 4);
  const int64_t s_count = static_cast<int64_t>(offsets.size()) - 1;
  const int64_t stride = static_cast<int64_t>(model.size() / 4 / counts.size());
  IcpReference r;
  r.sums.assign(s_count * kIcpSumWords, 0.0f);
  r.match.assign(n, -1);
  for (int64_t s = 0; s < s_count; ++s) {
    const float* pose = &poses[s * kIcpPoseWords];
    if (pose[13] == 0) continue;
    const int64_t cls = s / per_class;
    double acc[kIcpSumWords] = {};
    for (int32_t k = offsets[s]; k < offsets[s + 1]; ++k) {
      const float* q = &points[k * 4];
      float b[3], local[3];
      for (int i = 0; i < 3; ++i)
        b[i] = q[i] - pose[9 + i];
      for (int j = 0; j < 3; ++j)
        local[j] = pose[0 + j] * b[0] + pose[3 + j] * b[1] + pose[6 + j] * b[2];
      float best = pose[12] * pose[12];
      int32_t best_m = -1;
      for (int32_t m = 0; m < counts[cls]; ++m) {
        const float* a = &model[(cls * stride + m) * 4];
        const float dx = a[0] - local[0], dy = a[1] - local[1], dz = a[2] - local[2];
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < best) {
          best = d2;
          best_m = m;
        }
      }
      r.match[k] = best_m;
      if (best_m < 0) continue;
      const float* a = &model[(cls * stride + best_m) * 4];
      acc[0] += 1;
      for (int i = 0; i < 3; ++i) {
        acc[1 + i] += a[i];
        acc[4 + i] += b[i];
        for (int j = 0; j < 3; ++j)
          acc[7 + 3 * i + j] += double(a[i]) * b[j];
      }
    }
    for (int k = 0; k < kIcpSumWords; ++k)
      r.sums[s * kIcpSumWords + k] = static_cast<float>(acc[k]);
  }
  return r;
}

}  // namespace pvn3d::kernels
