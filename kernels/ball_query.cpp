#include "kernels/ball_query.h"

#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/loop_budget.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"
#include "runtime/int_math.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;
constexpr uint32_t kSubgroupOps = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_BALLOT_BIT;

}  // namespace

const char* ball_query_variant_name(BallQueryVariant v) {
  return enum_name(kBallQueryVariantNames, v);
}

BallQueryVariant parse_ball_query_variant(const std::string& name) {
  return parse_enum(kBallQueryVariantNames, name, "ball query variant");
}

BallQueryOp::BallQueryOp(std::vector<BallQueryScale> scales, BallQueryVariant variant)
    : scales_(std::move(scales)), variant_(variant) {
  if (scales_.empty() || scales_.size() > kBallQueryMaxScales)
    throw std::invalid_argument("ball_query takes 1 to " + std::to_string(kBallQueryMaxScales) +
                                " scales, got " + std::to_string(scales_.size()));
  for (size_t s = 0; s < scales_.size(); ++s) {
    const std::string what = "ball_query scale " + std::to_string(s);
    if (!(scales_[s].radius > 0))
      throw std::invalid_argument(what + ": the radius must be positive");
    if (scales_[s].nsample < 1) throw std::invalid_argument(what + ": nsample must be >= 1");
    total_ += scales_[s].nsample;
  }
}

std::vector<TensorDesc> BallQueryOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "xyz, centres");
  expect_xyz(in[0], "input xyz");
  expect_xyz(in[1], "input centres");
  const int64_t n = in[0].shape[1], npoint = in[1].shape[1];
  checked_u32(3 * n, "3 x N");
  checked_u32(npoint * total_, "npoint x sum nsample");
  checked_u32(n + total_, "N + sum nsample");
  return {i32({npoint, total_}), f32({ceil_div(n, kBallQueryBlock), 8})};
}

void BallQueryOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                         const std::vector<BoundTensor>& out) const {
  const int64_t n = in[0].desc.shape[1], npoint = in[1].desc.shape[1];
  const DeviceLimits& lim = rec.device().limits;
  const bool has_subgroups =
      (lim.subgroup_compute_ops & kSubgroupOps) == kSubgroupOps && lim.subgroup_size >= 1;
  BallQueryVariant variant = variant_;
  if (variant == BallQueryVariant::kAuto)
    variant = has_subgroups ? BallQueryVariant::kSubgroup : BallQueryVariant::kInvocation;
  if (variant == BallQueryVariant::kSubgroup && !has_subgroups)
    throw std::invalid_argument("the subgroup ball query needs subgroup ballot in compute shaders");
  // One subgroup per centre: enough workgroups that each subgroup scans at most a few centres.
  const int64_t subgroups_per_group =
      std::max<int64_t>(1, kLocal / std::max<uint32_t>(1, lim.subgroup_size));
  const int64_t groups =
      std::min<int64_t>(ceil_div(npoint, subgroups_per_group), lim.max_compute_workgroup_count[0]);
  const int64_t blocks = ceil_div(n, kBallQueryBlock);
  const int64_t width = std::max<uint32_t>(1, lim.subgroup_size);
  // Loop runs per SIMD group (docs/developing.md, "The loop budget"). Invocation variant: the
  // block loop, in each of its runs the point loop (BLOCK / 4 and its failing test) whether or
  // not the block is skipped, and the padding loops. Subgroup variant, per centre: the batch
  // loop over blocks, the loop over a batch's near blocks (one more run per batch), the point
  // loop in each of those runs, and the padding loops.
  const int64_t centres = ceil_div(npoint, groups * subgroups_per_group);
  const int64_t batches = ceil_div(blocks, width), per_block = ceil_div(kBallQueryBlock, width);
  const int64_t iterations =
      variant == BallQueryVariant::kSubgroup
          ? centres * ((batches + 1) + (blocks + batches + 1) * (per_block + 2) +
                       ceil_div(total_, width) + kBallQueryMaxScales + 1) +
                1
          : (blocks + 1) * (kBallQueryBlock / 4 + 2) + total_ + kBallQueryMaxScales;
  expect_within_loop_budget(rec, static_cast<uint64_t>(iterations),
                            "ball_query over N = " + std::to_string(n) + " points");
  for (int i = 0; i < 2; ++i)
    if (!rec.texel_buffer_fits(VK_FORMAT_R32_SFLOAT,
                               static_cast<uint64_t>(in[i].desc.shape.numel())))
      throw std::invalid_argument(std::string(i ? "centres" : "xyz") + " " + in[i].desc.str() +
                                  " is larger than this device's texel buffers");
  struct BoundsPush {
    uint32_t n, blocks;
    PVN3D_PUSH_FIELDS(BoundsPush, n, blocks)
  } bounds_push{static_cast<uint32_t>(n), static_cast<uint32_t>(blocks)};
  const Pipeline& bounds_pipe =
      rec.pipeline(shaders::ball_query_bounds,
                   SpecConstants().set(0, kLocal).set(1, static_cast<uint32_t>(kBallQueryBlock)));
  const Binding bounds_bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                                     Binding::write(out[1])};
  rec.dispatch(bounds_pipe, bounds_bindings, bounds_push,
               grid_1d(static_cast<uint64_t>(blocks), kLocal, lim));

  struct Push {
    uint32_t n, npoint, total, blocks;
    Vec4<float> radius2;
    Vec4<uint32_t> nsample;
    Vec4<uint32_t> offset;
    float reach2;
    PVN3D_PUSH_FIELDS(Push, n, npoint, total, blocks, radius2, nsample, offset, reach2)
  } push{};
  push.n = static_cast<uint32_t>(n);
  push.npoint = static_cast<uint32_t>(npoint);
  push.total = static_cast<uint32_t>(total_);
  push.blocks = static_cast<uint32_t>(blocks);
  const std::vector<int64_t> offsets = ball_query_offsets(scales_);
  for (size_t s = 0; s < scales_.size(); ++s) {
    push.radius2[s] = scales_[s].radius * scales_[s].radius;  // float32, as the official kernel
    push.nsample[s] = static_cast<uint32_t>(scales_[s].nsample);
    push.offset[s] = static_cast<uint32_t>(offsets[s]);
    // The block skip's margin (see shaders/ball_query.comp): 16 times the worst rounding.
    push.reach2 = std::max(push.reach2, push.radius2[s] * (1.0f + 1e-5f));
  }
  SpecConstants spec;
  spec.set(0, kLocal)
      .set(1, static_cast<uint32_t>(scales_.size()))
      .set(2, static_cast<uint32_t>(kBallQueryBlock));
  const Binding bindings[] = {Binding::texel_read(in[0], VK_FORMAT_R32_SFLOAT),
                              Binding::texel_read(in[1], VK_FORMAT_R32_SFLOAT),
                              Binding::texel_read(out[1], VK_FORMAT_R32G32B32A32_SFLOAT),
                              Binding::write(out[0])};
  if (variant == BallQueryVariant::kSubgroup) {
    const Pipeline& pipe = rec.pipeline(shaders::ball_query_subgroup, spec);
    rec.dispatch(pipe, bindings, push, {static_cast<uint32_t>(groups), 1, 1});
  } else {
    const Pipeline& pipe = rec.pipeline(shaders::ball_query, spec);
    rec.dispatch(pipe, bindings, push, grid_1d(static_cast<uint64_t>(npoint), kLocal, lim));
  }
}

std::vector<int64_t> ball_query_offsets(std::span<const BallQueryScale> scales) {
  std::vector<int64_t> offsets;
  int64_t o = 0;
  for (const BallQueryScale& s : scales) {
    offsets.push_back(o);
    o += s.nsample;
  }
  return offsets;
}

TensorId add_ball_query(Graph& g, const std::string& name, TensorId xyz, TensorId centres,
                        std::vector<BallQueryScale> scales, BallQueryVariant variant) {
  return g.add(name, std::make_shared<BallQueryOp>(std::move(scales), variant), {xyz, centres})[0];
}

std::vector<float> ball_query_bounds_reference(std::span<const float> xyz, int64_t n) {
  const int64_t blocks = ceil_div(n, kBallQueryBlock);
  std::vector<float> bounds(static_cast<size_t>(8 * blocks), 0.0f);
  for (int64_t b = 0; b < blocks; ++b) {
    for (int64_t r = 0; r < 3; ++r) {
      const auto first = xyz.begin() + r * n + b * kBallQueryBlock;
      const auto last = xyz.begin() + r * n + std::min(n, (b + 1) * kBallQueryBlock);
      bounds[8 * b + r] = *std::min_element(first, last);
      bounds[8 * b + 4 + r] = *std::max_element(first, last);
    }
  }
  return bounds;
}

std::vector<int32_t> ball_query_reference(std::span<const float> xyz, int64_t n,
                                          std::span<const float> centres, int64_t npoint,
                                          std::span<const BallQueryScale> scales) {
  const std::vector<int64_t> offsets = ball_query_offsets(scales);
  int64_t total = 0;
  for (const BallQueryScale& s : scales)
    total += s.nsample;
  std::vector<int32_t> idx(static_cast<size_t>(npoint * total), 0);
  for (size_t s = 0; s < scales.size(); ++s) {
    const float r2 = scales[s].radius * scales[s].radius;
    for (int64_t j = 0; j < npoint; ++j) {
      const float cx = centres[j], cy = centres[npoint + j], cz = centres[2 * npoint + j];
      int32_t* row = idx.data() + j * total + offsets[s];
      int64_t count = 0;
      for (int64_t k = 0; k < n && count < scales[s].nsample; ++k) {
        const float dx = cx - xyz[k], dy = cy - xyz[n + k], dz = cz - xyz[2 * n + k];
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < r2) {
          if (count == 0)
            for (int64_t l = 0; l < scales[s].nsample; ++l)
              row[l] = static_cast<int32_t>(k);
          row[count++] = static_cast<int32_t>(k);
        }
      }
    }
  }
  return idx;
}

}  // namespace pvn3d::kernels
