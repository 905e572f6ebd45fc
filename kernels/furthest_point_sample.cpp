#include "kernels/furthest_point_sample.h"

#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/loop_budget.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

// Defaults measured on lavapipe (bench/RESULTS.md, "point branch"). A CPU driver runs a workgroup
// on one thread, 8 lanes at a time, and every barrier switches through all of its 8-lane slices:
// the fewer invocations the better, down to where the unrolled per-invocation loop (kCpuLoopPer
// points) makes LLVM's compile time explode (192: 1 s, 384: 20 s, 768: 80 s). A GPU wants a full
// workgroup.
constexpr uint32_t kCpuMinLocal = 64;
constexpr uint32_t kCpuLoopPer = 192;
constexpr uint32_t kGpuLoopLocal = 1024;
// The loop variant keeps at most this many points per invocation in registers; larger clouds go
// to the step variant.
constexpr uint32_t kMaxLoopPer = 256;
// Picks per dispatch of the loop variant. Lavapipe ends every loop of a shader once 65535
// iterations have run in one invocation (all loops share the count); a pick costs one iteration of
// the pick loop, and at most 32 more if the compiler kept the reduction's loops, so 1900 picks
// per dispatch are safe even then.
constexpr uint32_t kLoopPicksPerDispatch = 1900;
// The step variant: 2 workgroups of 64 were the fastest shape on lavapipe's 2 threads (8 were
// 2.4x slower); a GPU wants many workgroups (not measured on one yet).
constexpr uint32_t kStepLocal = 64;
constexpr uint32_t kCpuStepGroups = 2;
constexpr uint32_t kGpuStepGroups = 32;
// The subgroup variant's operations (shaders/furthest_point_sample_subgroup.comp).
constexpr uint32_t kFpsSubgroupOps =
    VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;

}  // namespace

bool fps_subgroup_supported(const DeviceInfo& device) {
  return (device.limits.subgroup_compute_ops & kFpsSubgroupOps) == kFpsSubgroupOps;
}

FpsVariant resolve_fps_variant(FpsVariant requested, const std::string& forced,
                               const DeviceInfo& device, uint32_t n, uint32_t local) {
  FpsVariant v = requested;
  if (v == FpsVariant::kAuto && !forced.empty()) v = parse_fps_variant(forced);
  const uint32_t per = (n + local - 1) / local;
  if (v == FpsVariant::kAuto) {
    // The subgroup variant wherever the device has its operations: on lavapipe it was faster
    // than the loop variant on Mesa 22.3 (21.4 against 27.3 ms at N = 12288, npoint = 2048) and
    // slightly faster on Mesa 25.0 (19.3 against 21.0 ms; bench/RESULTS.md, "FPS: subgroup
    // reduction"). On GPUs this choice is NOT YET MEASURED; scripts/gpu-check.sh runs its
    // conformance cases there and times it inside the full network.
    if (per > kMaxLoopPer)
      v = FpsVariant::kStep;
    else if (fps_subgroup_supported(device))
      v = FpsVariant::kSubgroup;
    else
      v = FpsVariant::kLoop;
  }
  if (v == FpsVariant::kSubgroup && !fps_subgroup_supported(device)) {
    std::string missing;
    const uint32_t ops = device.limits.subgroup_compute_ops;
    if (!(ops & VK_SUBGROUP_FEATURE_BASIC_BIT)) missing = "basic";
    if (!(ops & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT))
      missing += std::string(missing.empty() ? "" : " and ") + "arithmetic";
    throw std::invalid_argument(
        "furthest_point_sample: the subgroup variant needs subgroup basic and arithmetic "
        "operations in compute shaders; " +
        device.name + " lacks subgroup " + missing + " there (use the loop or step variant)");
  }
  if ((v == FpsVariant::kLoop || v == FpsVariant::kSubgroup) && per > kMaxLoopPer)
    throw std::invalid_argument(
        "furthest_point_sample: N = " + std::to_string(n) + " needs " + std::to_string(per) +
        " points per invocation at " + std::to_string(local) + " invocations, more than the " +
        std::to_string(kMaxLoopPer) + " the " + fps_variant_name(v) + " variant holds");
  return v;
}

const char* fps_variant_name(FpsVariant v) {
  return enum_name(kFpsVariantNames, v);
}

FpsVariant parse_fps_variant(const std::string& name) {
  return parse_enum(kFpsVariantNames, name, "FPS variant");
}

FurthestPointSampleOp::FurthestPointSampleOp(int64_t npoint, FpsOptions options)
    : npoint_(npoint), options_(options) {
  if (npoint < 1)
    throw std::invalid_argument("furthest_point_sample needs npoint >= 1, got " +
                                std::to_string(npoint));
  if (options.groups > kFpsMaxGroups)
    throw std::invalid_argument(
        "furthest_point_sample: groups = " + std::to_string(options.groups) + " is more than " +
        std::to_string(kFpsMaxGroups));
}

std::vector<TensorDesc> FurthestPointSampleOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "xyz");
  expect_xyz(in[0], "input xyz");
  const int64_t n = in[0].shape[1];
  checked_u32(3 * n, "3 x N");
  checked_u32(3 * npoint_, "3 x npoint");
  return {i32({npoint_}), f32({3, npoint_}),
          TensorDesc{Shape{n + 4 * int64_t{kFpsMaxGroups}}, DType::kU32}};
}

void FurthestPointSampleOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                                   const std::vector<BoundTensor>& out) const {
  const uint32_t n = static_cast<uint32_t>(in[0].desc.shape[1]);
  const uint32_t npoint = static_cast<uint32_t>(npoint_);
  const DeviceLimits& lim = rec.device().limits;
  const uint32_t max_local =
      std::min({lim.max_compute_workgroup_invocations, lim.max_compute_workgroup_size[0], 4096u});

  uint32_t local = options_.local;
  if (local == 0 && rec.device().is_cpu()) {
    local = kCpuMinLocal;
    while (local < max_local && (n + local - 1) / local > kCpuLoopPer)
      local *= 2;
  }
  if (local == 0) local = kGpuLoopLocal;
  local = std::min(local, max_local);
  const uint32_t per = (n + local - 1) / local;
  const FpsVariant variant =
      resolve_fps_variant(options_.variant, rec.variant_override("fps"), rec.device(), n, local);

  if (variant == FpsVariant::kLoop || variant == FpsVariant::kSubgroup) {
    const bool subgroup = variant == FpsVariant::kSubgroup;
    SpecConstants spec;
    spec.set(0, local).set(1, local).set(2, per);
    const Pipeline& pipe = rec.pipeline(
        subgroup ? shaders::furthest_point_sample_subgroup : shaders::furthest_point_sample, spec);
    // Each dispatch resumes from the index the previous one picked last.
    const Binding bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                                Binding::read_write(out[0]), Binding::write(out[1]),
                                Binding::read_write(out[2])};
    uint32_t chunk = kLoopPicksPerDispatch;
    if (subgroup) {
      // Per pick and SIMD group: one run of the pick loop, and the candidates' loop over
      // gl_NumSubgroups slots, width at a time, width at least 1 in a partial subgroup, plus its
      // failing test.
      const uint32_t subgroups =
          (local + std::max(lim.subgroup_size, 1u) - 1) / std::max(lim.subgroup_size, 1u);
      const uint64_t per_pick = uint64_t{subgroups} + 2;
      const uint32_t budget = rec.device().loop_budget;
      if (budget > 64)
        chunk = static_cast<uint32_t>(std::clamp<uint64_t>((budget - 64) / per_pick, 1, chunk));
      if (options_.picks_per_dispatch) chunk = options_.picks_per_dispatch;
      expect_within_loop_budget(
          rec, uint64_t{chunk} * per_pick + 8,
          "furthest_point_sample (subgroup) at " + std::to_string(chunk) + " picks per dispatch");
    } else if (options_.picks_per_dispatch) {
      chunk = options_.picks_per_dispatch;
    }
    for (uint32_t first = 0; first < npoint; first += chunk) {
      struct Push {
        uint32_t n, npoint, first, last;
        PVN3D_PUSH_FIELDS(Push, n, npoint, first, last)
      } push{n, npoint, first, std::min(npoint, first + chunk)};
      rec.dispatch(pipe, bindings, push, {1, 1, 1});
    }
    return;
  }

  const uint32_t step_local = std::min(options_.local ? options_.local : kStepLocal, max_local);
  const uint32_t groups = options_.groups         ? options_.groups
                          : rec.device().is_cpu() ? kCpuStepGroups
                                                  : kGpuStepGroups;
  // The candidates' loop (groups), the strided scan and the workgroup's final loop (local).
  expect_within_loop_budget(rec, groups + n / (uint64_t{groups} * step_local) + step_local + 8,
                            "furthest_point_sample (step) over N = " + std::to_string(n));
  SpecConstants spec;
  spec.set(0, step_local).set(1, step_local);
  const Pipeline& pipe = rec.pipeline(shaders::furthest_point_sample_step, spec);
  // Each step writes its pick; the running state is in the scratch.
  const Binding bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                              Binding::write(out[0]), Binding::write(out[1]),
                              Binding::read_write(out[2])};
  for (uint32_t j = 1; j <= npoint; ++j) {
    struct Push {
      uint32_t n, npoint, groups, j;
      PVN3D_PUSH_FIELDS(Push, n, npoint, groups, j)
    } push{n, npoint, groups, j};
    rec.dispatch(pipe, bindings, push, {j == npoint ? 1u : groups, 1, 1});
  }
}

FpsResult add_furthest_point_sample(Graph& g, const std::string& name, TensorId xyz, int64_t npoint,
                                    FpsOptions options) {
  auto outs = g.add(name, std::make_shared<FurthestPointSampleOp>(npoint, options), {xyz});
  return {outs[0], outs[1]};
}

FpsReference furthest_point_sample_reference(std::span<const float> xyz, int64_t n,
                                             int64_t npoint) {
  FpsReference r;
  r.idx.assign(static_cast<size_t>(npoint), 0);
  r.centres.assign(static_cast<size_t>(3 * npoint), 0.0f);
  const float* x = xyz.data();
  const float* y = x + n;
  const float* z = y + n;
  std::vector<float> temp(static_cast<size_t>(n), 1e10f);
  int64_t old = 0;
  for (int64_t j = 0; j < npoint; ++j) {
    if (j > 0) {
      float best = -1.0f;
      int64_t besti = 0;
      for (int64_t k = 0; k < n; ++k) {
        // Each operation rounds to float (no FMA contraction in ISO C++ mode on our targets).
        const float mag = x[k] * x[k] + y[k] * y[k] + z[k] * z[k];
        if (static_cast<double>(mag) <= 1e-3) continue;
        const float dx = x[k] - x[old], dy = y[k] - y[old], dz = z[k] - z[old];
        const float d = dx * dx + dy * dy + dz * dz;
        temp[k] = std::min(d, temp[k]);
        if (temp[k] > best) {  // strict: the lowest index among equal distances
          best = temp[k];
          besti = k;
        }
      }
      old = besti;
    }
    r.idx[j] = static_cast<int32_t>(old);
    if (n > 0) {
      r.centres[j] = x[old];
      r.centres[npoint + j] = y[old];
      r.centres[2 * npoint + j] = z[old];
    }
  }
  return r;
}

}  // namespace pvn3d::kernels
