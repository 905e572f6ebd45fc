#include "kernels/knn_normals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include "kernels/mean_shift.h"
#include "kernels/scan.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;
// The search shader's push constants hold the first node of at most this many levels.
constexpr int kMaxLevels = 15;
// The walk position packs a leaf coordinate into 13 bits.
constexpr int64_t kMaxLeavesPerSide = 8192;
// knn_leaf_fill writes a leaf's entries, copies included, in one loop: with at most 60000
// sampled points and leaves of at most 32 x 32 pixels a SIMD group runs at most
// 2 * 1024 + 2 + 60000 loop iterations there, inside lavapipe's 65535.
constexpr int64_t kMaxSampled = 60000;

int floor_log2(int64_t v) {
  int r = 0;
  while (v >>= 1)
    ++r;
  return r;
}

int64_t ceil_div(int64_t a, int64_t b) {
  return (a + b - 1) / b;
}

}  // namespace

KnnPlan plan_knn_normals(int64_t height, int64_t width, int64_t queries,
                         const KnnNormalsOptions& options, uint32_t device_loop_budget) {
  KnnPlan plan;
  if (options.tile != 0) {
    if (options.tile < 4 || options.tile > 32 || (options.tile & (options.tile - 1)) != 0)
      throw std::invalid_argument("knn_normals: the leaf side must be 4, 8, 16 or 32, got " +
                                  std::to_string(options.tile));
    plan.tile_shift = floor_log2(options.tile);
  } else if (options.sampled) {
    // About 10 sampled points per leaf: fewer leaves to visit, few points to scan in each.
    const double density = std::min(1.0, double(queries) / double(height * width));
    plan.tile_shift = 2;
    while (plan.tile_shift < 5 && double(int64_t{1} << (2 * plan.tile_shift)) * density < 10)
      ++plan.tile_shift;
  }
  const int64_t tile = int64_t{1} << plan.tile_shift;
  plan.leaves_x = ceil_div(width, tile);
  plan.leaves_y = ceil_div(height, tile);
  plan.leaves = plan.leaves_x * plan.leaves_y;
  while (((plan.leaves_x - 1) >> plan.top) > 0 || ((plan.leaves_y - 1) >> plan.top) > 0)
    ++plan.top;
  int64_t next = 0;
  for (int l = 0; l <= plan.top; ++l) {
    plan.base.push_back(next);
    next += (((plan.leaves_x - 1) >> l) + 1) * (((plan.leaves_y - 1) >> l) + 1);
  }
  plan.nodes = next;
  plan.entries = options.sampled ? queries : height * width;
  const int64_t per_iteration_entries = plan.entries_per_iteration;
  // Every node above the leaves tested once and left once; a leaf tested in the iteration that
  // scans its first entries, `entries_per_iteration` of them an iteration.
  plan.longest_walk = 2 * (plan.nodes - plan.leaves) + plan.leaves +
                      ceil_div(plan.entries, per_iteration_entries) + 1;
  const int64_t budget =
      options.loop_budget < 0 ? int64_t{device_loop_budget} : options.loop_budget;
  if (budget > 0) {
    // What the search shader's loops cost a SIMD group (shaders/knn_search.comp), whatever its
    // lanes do: per walk iteration the walk loop, the loop over at most `entries_per_iteration`
    // entries (one more body run for its failing test) and in each of those runs the heap's sift
    // loop, at most floor(log2 K) + 1 runs (a loop costs one run even when no lane enters it:
    // lavapipe does not branch around code without active lanes); per dispatch three loops over
    // the heap (fill, load, save) and the walk loop's last, failing test; 64 to spare.
    const int64_t per_iteration = 1 + (per_iteration_entries + 1) * (1 + floor_log2(options.k) + 1);
    const int64_t fixed = 3 * (options.k + 1) + per_iteration + 64;
    plan.budget = (budget - fixed) / per_iteration - 1;
    if (plan.budget < 16)
      throw std::invalid_argument("knn_normals: a loop budget of " + std::to_string(budget) +
                                  " is too small for K = " + std::to_string(options.k));
    plan.passes = static_cast<int>(ceil_div(plan.longest_walk, plan.budget));
  }
  return plan;
}

KnnNormalsOp::KnnNormalsOp(KnnNormalsOptions options) : options_(options) {
  if (options.k < 3 || options.k > 127)
    throw std::invalid_argument("knn_normals: k must be in 3..127");
  if (options.loop_budget < -1)
    throw std::invalid_argument("knn_normals: the loop budget must be -1, 0 or positive");
}

std::vector<TensorDesc> KnnNormalsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 2, "xyz, queries");
  expect_dtype(in[0], DType::kF32, "xyz");
  if (in[0].shape.rank() != 3 || in[0].shape[0] != 3 || in[0].shape[1] < 1 || in[0].shape[2] < 1)
    throw std::invalid_argument("xyz must be [3, H, W], got " + in[0].str());
  expect_count_fits(in[0].shape.numel(), "xyz");
  expect_dtype(in[1], DType::kI32, "queries");
  expect_rank(in[1], 1, "queries [Q]");
  const int64_t h = in[0].shape[1], w = in[0].shape[2], q = in[1].shape[0];
  if (q < 1) throw std::invalid_argument("queries is empty");
  if (options_.sampled && q > kMaxSampled)
    throw std::invalid_argument(std::to_string(q) + " sampled points, more than the " +
                                std::to_string(kMaxSampled) + " the sampled cloud supports");
  // The state is sized for a split walk, whatever the device: infer() does not know it.
  KnnNormalsOptions sizing = options_;
  if (sizing.loop_budget < 0) sizing.loop_budget = 65535;
  const KnnPlan plan = plan_knn_normals(h, w, q, sizing, 0);
  if (plan.leaves_x > kMaxLeavesPerSide || plan.leaves_y > kMaxLeavesPerSide ||
      plan.top >= kMaxLevels)
    throw std::invalid_argument("xyz " + in[0].str() + " is larger than knn_normals supports (" +
                                std::to_string(kMaxLeavesPerSide << plan.tile_shift) +
                                " pixels a side)");
  // Flags and neighbours always, the walk's state when it may be resumed.
  const int64_t state = q * (1 + options_.k + (options_.loop_budget == 0 ? 0 : 4 + options_.k));
  expect_count_fits(state, "the search state of " + std::to_string(q) + " queries");
  return {f32({3, q}),
          i32({4}),
          i32({options_.sampled ? h * w : 1}),
          i32({plan.leaves}),
          i32({plan.leaves}),
          i32({scan_blocks(plan.leaves) + 1}),
          f32({std::max<int64_t>(plan.entries, 1), 4}),
          f32({2 * plan.nodes, 4}),
          i32({state})};
}

void KnnNormalsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                          const std::vector<BoundTensor>& out) const {
  const int64_t h = in[0].desc.shape[1], w = in[0].desc.shape[2], q = in[1].desc.shape[0];
  const KnnPlan plan = plan_knn_normals(h, w, q, options_, rec.device().loop_budget);
  const DeviceLimits& lim = rec.device().limits;
  const BoundTensor &normals = out[0], &stats = out[1], &member = out[2], &counts = out[3],
                    &offsets = out[4], &sums = out[5], &entries = out[6], &boxes = out[7],
                    &state = out[8];
  if (!rec.texel_buffer_fits(VK_FORMAT_R32G32B32A32_SFLOAT, entries.desc.shape[0]) ||
      !rec.texel_buffer_fits(VK_FORMAT_R32G32B32A32_SFLOAT, boxes.desc.shape[0]))
    throw std::invalid_argument("the cloud of xyz " + in[0].desc.str() +
                                " does not fit this device's texel buffers");
  const uint32_t pixels = static_cast<uint32_t>(h * w), queries = static_cast<uint32_t>(q);

  const Binding clear[] = {Binding::write(stats)};
  struct ClearPush {
    int32_t passes;
    PVN3D_PUSH_FIELDS(ClearPush, passes)
  } clear_push{plan.passes};
  rec.dispatch(rec.pipeline(shaders::knn_normals_clear, SpecConstants()), clear, clear_push,
               {1, 1, 1});
  if (options_.sampled) {
    struct MemberPush {
      uint32_t pixels, queries;
      PVN3D_PUSH_FIELDS(MemberPush, pixels, queries)
    } push{pixels, queries};
    const Binding b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read_write(member)};
    for (int mode = 0; mode < 2; ++mode)
      rec.dispatch(
          rec.pipeline(shaders::knn_member, SpecConstants().set(0, kLocal).set_int(1, mode)), b,
          push, grid_1d(mode == 0 ? pixels : queries, kLocal, lim));
  }
  struct LeafPush {
    uint32_t width, height, leaves_x, leaves;
    PVN3D_PUSH_FIELDS(LeafPush, width, height, leaves_x, leaves)
  } leaf_push{static_cast<uint32_t>(w), static_cast<uint32_t>(h),
              static_cast<uint32_t>(plan.leaves_x), static_cast<uint32_t>(plan.leaves)};
  const SpecConstants leaf_spec =
      SpecConstants().set(0, kLocal).set_bool(1, options_.sampled).set_int(2, plan.tile_shift);
  const auto leaf_grid = grid_1d(leaf_push.leaves, kLocal, lim);
  const Binding count_b[] = {Binding::read(in[0]), Binding::read(member), Binding::write(counts)};
  rec.dispatch(rec.pipeline(shaders::knn_leaf_count, leaf_spec), count_b, leaf_push, leaf_grid);
  record_exclusive_scan(rec, counts, offsets, sums, plan.leaves);
  const Binding fill_b[] = {Binding::read(in[0]), Binding::read(member), Binding::read(offsets),
                            Binding::write(entries), Binding::write(boxes)};
  rec.dispatch(rec.pipeline(shaders::knn_leaf_fill, leaf_spec), fill_b, leaf_push, leaf_grid);
  const Pipeline& box_pipe = rec.pipeline(shaders::knn_node_boxes, SpecConstants().set(0, kLocal));
  const Binding box_b[] = {Binding::read_write(boxes)};
  for (int l = 1; l <= plan.top; ++l) {
    struct BoxPush {
      uint32_t below_base, below_columns, below_rows, base, columns, nodes;
      PVN3D_PUSH_FIELDS(BoxPush, below_base, below_columns, below_rows, base, columns, nodes)
    } push{
        static_cast<uint32_t>(plan.base[l - 1]),
        static_cast<uint32_t>(((plan.leaves_x - 1) >> (l - 1)) + 1),
        static_cast<uint32_t>(((plan.leaves_y - 1) >> (l - 1)) + 1),
        static_cast<uint32_t>(plan.base[l]),
        static_cast<uint32_t>(((plan.leaves_x - 1) >> l) + 1),
        static_cast<uint32_t>((((plan.leaves_x - 1) >> l) + 1) * (((plan.leaves_y - 1) >> l) + 1))};
    rec.dispatch(box_pipe, box_b, push, grid_1d(push.nodes, kLocal, lim));
  }

  struct SearchPush {
    uint32_t width, height, queries;
    int32_t leaves_x, leaves_y, top, budget;
    uint32_t pass, last;
    std::array<int32_t, kMaxLevels> base;
    PVN3D_PUSH_FIELDS(SearchPush, width, height, queries, leaves_x, leaves_y, top, budget, pass,
                      last, base)
  } push{static_cast<uint32_t>(w),
         static_cast<uint32_t>(h),
         queries,
         static_cast<int32_t>(plan.leaves_x),
         static_cast<int32_t>(plan.leaves_y),
         plan.top,
         plan.budget > 0 ? static_cast<int32_t>(plan.budget) : INT32_MAX,
         0,
         0,
         {}};
  for (int l = 0; l <= plan.top; ++l)
    push.base[l] = static_cast<int32_t>(plan.base[l]);
  const Pipeline& pipe = rec.pipeline(
      shaders::knn_search, SpecConstants()
                               .set(0, kLocal)
                               .set_int(1, options_.k)
                               .set_int(2, plan.tile_shift)
                               .set_int(3, static_cast<int32_t>(plan.entries_per_iteration)));
  const Binding b[] = {Binding::read(in[0]),
                       Binding::read(in[1]),
                       Binding::texel_read(entries, VK_FORMAT_R32G32B32A32_SFLOAT),
                       Binding::texel_read(boxes, VK_FORMAT_R32G32B32A32_SFLOAT),
                       Binding::read_write(stats),
                       Binding::read_write(state)};
  const auto grid = grid_1d(queries, kLocal, lim);
  for (int pass = 0; pass < plan.passes; ++pass) {
    push.pass = static_cast<uint32_t>(pass);
    push.last = pass + 1 == plan.passes ? 1 : 0;
    rec.dispatch(pipe, b, push, grid);
  }
  struct PcaPush {
    uint32_t pixels, queries;
    PVN3D_PUSH_FIELDS(PcaPush, pixels, queries)
  } pca_push{pixels, queries};
  const Binding pca_b[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::read(state),
                           Binding::write(normals)};
  rec.dispatch(
      rec.pipeline(shaders::knn_normals, SpecConstants().set(0, kLocal).set_int(1, options_.k)),
      pca_b, pca_push, grid);
}

Normals add_knn_normals(Graph& g, const std::string& name, TensorId xyz, TensorId queries,
                        const KnnNormalsOptions& options) {
  auto o = g.add(name, std::make_shared<KnnNormalsOp>(options), {xyz, queries});
  return {o[0], o[1]};
}

std::vector<int32_t> all_pixels(int64_t pixels) {
  std::vector<int32_t> q(pixels);
  for (int64_t i = 0; i < pixels; ++i)
    q[i] = static_cast<int32_t>(i);
  return q;
}

std::array<float, 3> pca_normal(std::span<const float> xyz, int64_t pixels, int64_t query,
                                std::span<const int64_t> neighbours) {
  auto point = [&](int64_t q) {
    return Eigen::Vector3d(xyz[q], xyz[pixels + q], xyz[2 * pixels + q]);
  };
  const size_t k = neighbours.size();
  if (k < 3) return {0.0f, 0.0f, 0.0f};
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int64_t q : neighbours)
    mean += point(q);
  mean /= static_cast<double>(k);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int64_t q : neighbours) {
    const Eigen::Vector3d d = point(q) - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(k);
  if (cov.trace() <= 0) return {0.0f, 0.0f, 0.0f};
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);  // eigenvalues ascending
  if (n.dot(point(query)) > 0) n = -n;
  return {static_cast<float>(n[0]), static_cast<float>(n[1]), static_cast<float>(n[2])};
}

std::vector<float> knn_normals_reference(std::span<const float> xyz,
                                         std::span<const int32_t> queries, int64_t height,
                                         int64_t width, const KnnNormalsOptions& options) {
  const int64_t pixels = height * width;
  const int64_t nq = static_cast<int64_t>(queries.size());
  auto point = [&](int64_t q) {
    return std::array<float, 3>{xyz[q], xyz[pixels + q], xyz[2 * pixels + q]};
  };
  auto valid = [&](int64_t q) { return xyz[2 * pixels + q] > 0; };
  // The cloud: every valid pixel once, or the valid queries with their repeats.
  std::vector<int64_t> cloud;
  if (options.sampled) {
    for (int32_t q : queries)
      if (valid(q)) cloud.push_back(q);
  } else {
    for (int64_t q = 0; q < pixels; ++q)
      if (valid(q)) cloud.push_back(q);
  }
  std::vector<float> out(3 * nq, 0.0f);
  std::vector<std::pair<float, int64_t>> cand;
  for (int64_t i = 0; i < nq; ++i) {
    const int64_t p = queries[i];
    if (!valid(p)) continue;
    const auto pp = point(p);
    cand.clear();
    for (int64_t q : cloud) {
      const auto qq = point(q);
      cand.emplace_back(distance2_f32(pp.data(), qq.data()), q);
    }
    const size_t k = std::min<size_t>(options.k, cand.size());
    std::partial_sort(cand.begin(), cand.begin() + k, cand.end());
    std::vector<int64_t> nearest(k);
    for (size_t j = 0; j < k; ++j)
      nearest[j] = cand[j].second;
    const auto n = pca_normal(xyz, pixels, p, nearest);
    for (int c = 0; c < 3; ++c)
      out[c * nq + i] = n[c];
  }
  return out;
}

}  // namespace pvn3d::kernels
