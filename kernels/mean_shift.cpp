#include "kernels/mean_shift.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;
constexpr uint32_t kBlock = 4;  // seeds per block, as in the shaders
constexpr uint32_t kCpuMaxWorkgroups = 64;
// lavapipe (gallivm) stops all loops of an invocation (a SIMD group) after 65535 iterations in
// total. An invocation of mean_shift_step or mean_shift_select runs, per block it owns, the vote
// loop of its problem; a SIMD group whose lanes sit on a problem boundary runs the loops of both
// problems: count 2 x votes per block.
constexpr uint64_t kLoopBudget = 60000;
// Densities and slots share one 32-bit word in the shaders; mean_shift_densest loops over a whole
// problem in one invocation (lavapipe's loop budget).
constexpr int64_t kMaxSlots = 49152;

struct Push {
  uint32_t n, batches, groups, iteration;
  float bandwidth, tolerance;
  PVN3D_PUSH_FIELDS(Push, n, batches, groups, iteration, bandwidth, tolerance)
};

}  // namespace

MeanShiftOp::MeanShiftOp(MeanShiftOptions options) : options_(options) {
  if (!(options.bandwidth > 0) || !std::isfinite(options.bandwidth))
    throw std::invalid_argument("mean_shift: the bandwidth must be positive and finite");
  if (options.max_iterations < 1 || options.max_iterations > 10000)
    throw std::invalid_argument("mean_shift: max_iterations must be in 1..10000");
  if (!(options.tolerance >= 0) || !std::isfinite(options.tolerance))
    throw std::invalid_argument("mean_shift: the tolerance must be >= 0 and finite");
}

std::vector<TensorDesc> MeanShiftOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 3, "votes, offsets, slot_group");
  const TensorDesc& v = in[0];
  expect_dtype(v, DType::kF32, "votes");
  if (v.shape.rank() != 3 || v.shape[2] != 4)
    throw std::invalid_argument("votes must be [B, N, 4], got " + v.str());
  const int64_t b = v.shape[0], n = v.shape[1];
  if (n > kMaxSlots)
    throw std::invalid_argument("votes have " + std::to_string(n) + " slots, more than the " +
                                std::to_string(kMaxSlots) + " mean_shift supports");
  expect_dtype(in[1], DType::kI32, "offsets");
  expect_rank(in[1], 1, "offsets [groups + 1]");
  const int64_t groups = in[1].shape[0] - 1;
  if (groups < 1) throw std::invalid_argument("offsets must have at least 2 entries");
  expect_desc(in[2], i32({n}), "slot_group");
  expect_count_fits(b * n * 4, "votes");
  return {f32({b, groups, 4}), f32({b, n, 4}), i32({b, n}), i32({b, n}),
          i32({b, groups, kMeanShiftStateWords})};
}

void MeanShiftOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                         const std::vector<BoundTensor>& out) const {
  const BoundTensor &votes = in[0], &offsets = in[1], &slot_group = in[2];
  const BoundTensor &modes = out[0], &seeds = out[1], &density = out[2], &inliers = out[3],
                    &state = out[4];
  Push push{};
  push.batches = static_cast<uint32_t>(votes.desc.shape[0]);
  push.n = static_cast<uint32_t>(votes.desc.shape[1]);
  push.groups = static_cast<uint32_t>(offsets.desc.shape[0] - 1);
  push.bandwidth = options_.bandwidth;
  push.tolerance = options_.resolved_tolerance();

  const DeviceLimits& lim = rec.device().limits;
  const uint64_t slots = uint64_t{push.n} * push.batches;
  const uint64_t problems = uint64_t{push.batches} * push.groups;
  const SpecConstants spec = SpecConstants().set(0, kLocal);

  // Grid-stride dispatches over blocks of 4 slots (and over the problems).
  const uint64_t blocks = uint64_t{push.batches} * ((push.n + kBlock - 1) / kBlock);
  const uint64_t work = std::max(blocks, problems);
  uint64_t max_groups = options_.max_workgroups;
  if (max_groups == 0) max_groups = rec.device().is_cpu() ? kCpuMaxWorkgroups : UINT32_MAX;
  const uint64_t per_invocation = std::max<uint64_t>(1, kLoopBudget / (2 * push.n + 32));
  const uint64_t fewest = (work + per_invocation * kLocal - 1) / (per_invocation * kLocal);
  const uint64_t groups = std::max(std::min((work + kLocal - 1) / kLocal, max_groups), fewest);
  const std::array<uint32_t, 3> strided = grid_1d(groups * kLocal, kLocal, lim);

  const Binding init[] = {Binding::read(votes), Binding::read(offsets), Binding::write(seeds),
                          Binding::write(state)};
  rec.dispatch(rec.pipeline(shaders::mean_shift_init, spec), init, push,
               grid_1d(std::max(slots, problems), kLocal, lim));

  // The O(n^2) loops read the votes through a texel buffer (4x cheaper than storage-buffer
  // loads on lavapipe).
  if (!rec.texel_buffer_fits(VK_FORMAT_R32G32B32A32_SFLOAT, slots))
    throw std::invalid_argument("the votes (" + std::to_string(slots) +
                                " texels) do not fit a texel buffer on this device");
  const Binding votes_texel = Binding::texel_read(votes, VK_FORMAT_R32G32B32A32_SFLOAT);
  const Binding iterate[] = {votes_texel, Binding::read(offsets), Binding::read(slot_group),
                             Binding::read_write(seeds), Binding::read_write(state)};
  const Binding select[] = {votes_texel, Binding::read(offsets), Binding::read(slot_group),
                            Binding::write(density), Binding::read_write(state)};
  const Binding pick[] = {Binding::read(offsets), Binding::read(seeds), Binding::write(modes),
                          Binding::read_write(state)};
  const Pipeline& select_pipe = rec.pipeline(shaders::mean_shift_select, spec);
  const Pipeline& pick_pipe = rec.pipeline(shaders::mean_shift_modes, spec);
  const auto problem_grid = grid_1d(problems, kLocal, lim);
  if (options_.seeds == MeanShiftSeeds::kAll) {
    const Pipeline& step = rec.pipeline(shaders::mean_shift_step, spec);
    for (int t = 0; t < options_.max_iterations; ++t) {
      push.iteration = static_cast<uint32_t>(t);
      rec.dispatch(step, iterate, push, strided);
    }
    push.iteration = 0;
    rec.dispatch(select_pipe, select, push, strided);
    rec.dispatch(pick_pipe, pick, push, problem_grid);
  } else {
    // The densest vote first (it depends on the votes only), then only its seed moves; the modes
    // are picked again once it has.
    rec.dispatch(select_pipe, select, push, strided);
    rec.dispatch(pick_pipe, pick, push, problem_grid);
    const Binding densest[] = {votes_texel, Binding::read(offsets), Binding::read_write(seeds),
                               Binding::read_write(state)};
    const Pipeline& step = rec.pipeline(shaders::mean_shift_densest, spec);
    for (int t = 0; t < options_.max_iterations; ++t) {
      push.iteration = static_cast<uint32_t>(t);
      rec.dispatch(step, densest, push, problem_grid);
    }
    push.iteration = 0;
    rec.dispatch(pick_pipe, pick, push, problem_grid);
  }
  const Binding label[] = {Binding::read(votes), Binding::read(slot_group), Binding::read(state),
                           Binding::write(inliers)};
  rec.dispatch(rec.pipeline(shaders::mean_shift_inliers, spec), label, push, strided);
}

double MeanShiftOp::flops(const std::vector<TensorDesc>& in,
                          const std::vector<TensorDesc>& out) const {
  (void)in;
  (void)out;
  return 0;  // data-dependent: the vote counts and the iterations are known only on the device
}

MeanShiftTensors add_mean_shift(Graph& g, const std::string& name, TensorId votes, TensorId offsets,
                                TensorId slot_group, const MeanShiftOptions& options) {
  auto o = g.add(name, std::make_shared<MeanShiftOp>(options), {votes, offsets, slot_group});
  return {o[0], o[1], o[2], o[3], o[4]};
}

float distance2_f32(const float* a, const float* b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  const float xx = dx * dx, yy = dy * dy, zz = dz * dz;
  return (xx + yy) + zz;
}

MeanShiftReference mean_shift_reference(std::span<const float> votes, int64_t batches, int64_t n,
                                        std::span<const int32_t> offsets,
                                        const MeanShiftOptions& options) {
  const int64_t groups = static_cast<int64_t>(offsets.size()) - 1;
  const float bw = options.bandwidth;
  const float bw2 = bw * bw;
  const double tol = options.resolved_tolerance();
  MeanShiftReference r;
  r.modes.assign(batches * groups * 4, 0.0f);
  r.seeds.assign(votes.begin(), votes.end());
  r.density.assign(batches * n, 0);
  r.inliers.assign(batches * n, 0);
  r.iterations.assign(batches * groups, 0);
  for (int64_t b = 0; b < batches; ++b) {
    for (int64_t g = 0; g < groups; ++g) {
      const int64_t begin = offsets[g], end = offsets[g + 1];
      if (end <= begin) continue;
      auto vote = [&](int64_t s) { return &votes[(b * n + s) * 4]; };
      auto seed = [&](int64_t s) { return &r.seeds[(b * n + s) * 4]; };
      int64_t best = begin;
      for (int64_t s = begin; s < end; ++s) {
        int32_t count = 0;
        for (int64_t j = begin; j < end; ++j)
          count += distance2_f32(vote(s), vote(j)) < bw2 ? 1 : 0;
        r.density[b * n + s] = count;
        if (count > r.density[b * n + best]) best = s;
      }
      const bool all = options.seeds == MeanShiftSeeds::kAll;
      int iterations = 0;
      for (int t = 0; t < options.max_iterations; ++t) {
        double max_shift = 0;
        for (int64_t s = all ? begin : best; s < (all ? end : best + 1); ++s) {
          float* c = seed(s);
          double num[3] = {0, 0, 0}, den = 0;
          for (int64_t j = begin; j < end; ++j) {
            const float* a = vote(j);
            double d2 = 0;
            for (int k = 0; k < 3; ++k)
              d2 += (double(c[k]) - a[k]) * (double(c[k]) - a[k]);
            const double w = std::exp(-0.5 * d2 / (double(bw) * bw));
            for (int k = 0; k < 3; ++k)
              num[k] += w * a[k];
            den += w;
          }
          double shift2 = 0;
          for (int k = 0; k < 3; ++k) {
            const double next = den > 0 ? num[k] / den : c[k];
            shift2 += (next - c[k]) * (next - c[k]);
            c[k] = static_cast<float>(next);
          }
          max_shift = std::max(max_shift, std::sqrt(shift2));
        }
        ++iterations;
        if (max_shift < tol) break;
      }
      r.iterations[b * groups + g] = iterations;
      float* m = &r.modes[(b * groups + g) * 4];
      for (int k = 0; k < 3; ++k)
        m[k] = seed(best)[k];
      m[3] = static_cast<float>(end - begin);
      for (int64_t s = begin; s < end; ++s)
        r.inliers[b * n + s] = distance2_f32(vote(s), vote(best)) < bw2 ? 1 : 0;
    }
  }
  return r;
}

}  // namespace pvn3d::kernels
