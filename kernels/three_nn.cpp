#include "kernels/three_nn.h"

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;
// Lavapipe ends a shader's loops after 65535 iterations per invocation; the scan takes m.
constexpr int64_t kCpuLoopBudget = 65535;

}  // namespace

std::vector<TensorDesc> ThreeNnOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "unknown, known");
  expect_xyz(in[0], "input unknown");
  expect_xyz(in[1], "input known");
  const int64_t n = in[0].shape[1];
  checked_u32(3 * n, "3 x n");
  checked_u32(3 * in[1].shape[1], "3 x m");
  return {i32({n, 3}), f32({n, 3}), f32({n, 3})};
}

void ThreeNnOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                       const std::vector<BoundTensor>& out) const {
  const int64_t n = in[0].desc.shape[1], m = in[1].desc.shape[1];
  if (rec.device().is_cpu() && m + 8 > kCpuLoopBudget)
    throw std::invalid_argument("three_nn over m = " + std::to_string(m) +
                                " known points exceeds a CPU driver's budget of " +
                                std::to_string(kCpuLoopBudget) + " loop iterations per invocation");
  for (int i = 0; i < 2; ++i)
    if (!rec.texel_buffer_fits(VK_FORMAT_R32_SFLOAT,
                               static_cast<uint64_t>(in[i].desc.shape.numel())))
      throw std::invalid_argument("input " + std::to_string(i) + " " + in[i].desc.str() +
                                  " is larger than this device's texel buffers");
  struct Push {
    uint32_t n, m;
    PVN3D_PUSH_FIELDS(Push, n, m)
  } push{static_cast<uint32_t>(n), static_cast<uint32_t>(m)};
  const Pipeline& pipe = rec.pipeline(shaders::three_nn, SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                              Binding::texel_read(in[1], VK_FORMAT_R32_SFLOAT),
                              Binding::write(out[0]), Binding::write(out[1]),
                              Binding::write(out[2])};
  rec.dispatch(pipe, bindings, push, grid_1d(push.n, kLocal, rec.device().limits));
}

ThreeNnResult add_three_nn(Graph& g, const std::string& name, TensorId unknown, TensorId known) {
  auto outs = g.add(name, std::make_shared<ThreeNnOp>(), {unknown, known});
  return {outs[0], outs[1], outs[2]};
}

ThreeNnReference three_nn_reference(std::span<const float> unknown, int64_t n,
                                    std::span<const float> known, int64_t m) {
  ThreeNnReference r;
  r.idx.assign(static_cast<size_t>(3 * n), 0);
  r.dist2.assign(static_cast<size_t>(3 * n), 0.0f);
  r.weight.assign(static_cast<size_t>(3 * n), 0.0f);
  for (int64_t i = 0; i < n; ++i) {
    const float ux = unknown[i], uy = unknown[n + i], uz = unknown[2 * n + i];
    // The official kernel keeps the bests in doubles initialised to 1e40 and stores them as
    // float: an unfilled slot reads +inf.
    double best[3] = {1e40, 1e40, 1e40};
    int32_t besti[3] = {0, 0, 0};
    for (int64_t k = 0; k < m; ++k) {
      const float dx = ux - known[k], dy = uy - known[m + k], dz = uz - known[2 * m + k];
      const float d = dx * dx + dy * dy + dz * dz;
      int slot = d < best[0] ? 0 : d < best[1] ? 1 : d < best[2] ? 2 : 3;
      for (int s = 2; s > slot; --s) {
        best[s] = best[s - 1];
        besti[s] = besti[s - 1];
      }
      if (slot < 3) {
        best[slot] = d;
        besti[slot] = static_cast<int32_t>(k);
      }
    }
    double recip[3], norm = 0;
    for (int s = 0; s < 3; ++s) {
      r.idx[3 * i + s] = besti[s];
      r.dist2[3 * i + s] = static_cast<float>(best[s]);
      const double d = std::sqrt(static_cast<double>(r.dist2[3 * i + s]));
      recip[s] = std::isinf(d) ? 0.0 : 1.0 / (d + 1e-8);
      norm += recip[s];
    }
    for (int s = 0; s < 3; ++s)
      r.weight[3 * i + s] = static_cast<float>(recip[s] / norm);
  }
  return r;
}

}  // namespace pvn3d::kernels
