#include "kernels/knn_normals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include "kernels/camera.h"
#include "kernels/mean_shift.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {
constexpr uint32_t kLocal = 64;
// lavapipe ends an invocation's (a SIMD group's) loops after 65535 iterations in all, silently:
// the group runs the loops of its slowest lane plus every lane's heap sifts, and when one lane's
// window grows large the search of every other lane in its group is cut short too, with wrong
// normals and no error. A window of radius r costs about (2r + 1)^2 iterations. Radius 90 (33000)
// looked safe on smooth test scenes, but on real 160 x 120 frames lanes that jumped to radius ~87
// broke about 5 % of the normals (tests/conformance/knn_normals_test.cpp, real frame). At 40
// (6600) the sifts of a whole group fit with room; a search that needs more is reported as not
// proven exact (FrameInfo::approximate_normals). In the sampled cloud, a search that falls back
// to brute force after a window of radius 64 (about 17000) scans at most 30000 points. GPUs have
// no such limit.
constexpr int kCpuMaxRadius = 40;
constexpr int kCpuMaxRadiusSampled = 64;
constexpr int64_t kMaxSampled = 30000;
}  // namespace

KnnNormalsOp::KnnNormalsOp(KnnNormalsOptions options) : options_(options) {
  if (options.k < 3 || options.k > 127)
    throw std::invalid_argument("knn_normals: k must be in 3..127");
}

std::vector<TensorDesc> KnnNormalsOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 4, "xyz, queries, member, camera");
  expect_dtype(in[0], DType::kF32, "xyz");
  if (in[0].shape.rank() != 3 || in[0].shape[0] != 3)
    throw std::invalid_argument("xyz must be [3, H, W], got " + in[0].str());
  expect_count_fits(in[0].shape.numel(), "xyz");
  expect_dtype(in[1], DType::kI32, "queries");
  expect_rank(in[1], 1, "queries [Q]");
  const int64_t q = in[1].shape[0];
  // A search that falls back scans the whole sampled cloud after its window (lavapipe: at most
  // 65535 loop iterations per invocation, heap included).
  if (options_.sampled && q > kMaxSampled)
    throw std::invalid_argument(std::to_string(q) + " sampled points, more than the " +
                                std::to_string(kMaxSampled) + " one brute-force scan supports");
  expect_desc(in[2], i32({in[0].shape.numel_from(1)}), "member");
  expect_desc(in[3], f32({kCameraWords}), "camera");
  return {f32({3, q}), i32({4}), f32({q, 4})};
}

void KnnNormalsOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                          const std::vector<BoundTensor>& out) const {
  const int64_t h = in[0].desc.shape[1], w = in[0].desc.shape[2];
  // A first window holding about 1.5 K points (the sampled cloud covers N of H W pixels).
  const double density =
      options_.sampled ? std::min(1.0, double(in[1].desc.shape[0]) / double(h * w)) : 1.0;
  const int first =
      static_cast<int>(std::ceil(std::sqrt(1.5 * options_.k / (4.0 * density)) - 0.5));
  const int full = static_cast<int>(std::max(h, w));
  struct Push {
    uint32_t width, height;
    int32_t first_radius, max_radius;
    uint32_t queries;
    PVN3D_PUSH_FIELDS(Push, width, height, first_radius, max_radius, queries)
  } push{static_cast<uint32_t>(w), static_cast<uint32_t>(h), std::max(first, 1),
         rec.device().is_cpu()
             ? std::min(options_.sampled ? kCpuMaxRadiusSampled : kCpuMaxRadius, full)
             : full,
         static_cast<uint32_t>(in[1].desc.shape[0])};
  const Binding clear[] = {Binding::write(out[1])};
  rec.dispatch(rec.pipeline(shaders::knn_normals_clear, SpecConstants()), clear, NoPush{},
               {1, 1, 1});
  const auto grid = grid_1d(push.queries, kLocal, rec.device().limits);
  if (options_.sampled) {
    if (!rec.texel_buffer_fits(VK_FORMAT_R32G32B32A32_SFLOAT, push.queries))
      throw std::invalid_argument("the sampled points do not fit a texel buffer on this device");
    struct GatherPush {
      uint32_t pixels, queries;
      PVN3D_PUSH_FIELDS(GatherPush, pixels, queries)
    } gather{static_cast<uint32_t>(h * w), push.queries};
    const Binding g[] = {Binding::read(in[0]), Binding::read(in[1]), Binding::write(out[2])};
    rec.dispatch(rec.pipeline(shaders::knn_candidates, SpecConstants().set(0, kLocal)), g, gather,
                 grid);
  }
  const Pipeline& pipe = rec.pipeline(
      shaders::knn_normals,
      SpecConstants().set(0, kLocal).set_int(1, options_.k).set_bool(2, options_.sampled));
  // Without SAMPLED the candidates are never read (nor written).
  const Binding b[] = {
      Binding::read(in[0]),        Binding::read(in[1]),
      Binding::read(in[3]),        Binding::write(out[0]),
      Binding::read_write(out[1]), Binding::texel_read(out[2], VK_FORMAT_R32G32B32A32_SFLOAT),
      Binding::read(in[2])};
  rec.dispatch(pipe, b, push, grid);
}

Normals add_knn_normals(Graph& g, const std::string& name, TensorId xyz, TensorId queries,
                        TensorId member, TensorId camera, const KnnNormalsOptions& options) {
  auto o = g.add(name, std::make_shared<KnnNormalsOp>(options), {xyz, queries, member, camera});
  return {o[0], o[1]};
}

std::vector<int32_t> all_pixels(int64_t pixels) {
  std::vector<int32_t> q(pixels);
  for (int64_t i = 0; i < pixels; ++i)
    q[i] = static_cast<int32_t>(i);
  return q;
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
    if (k < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < k; ++j) {
      const auto qq = point(cand[j].second);
      mean += Eigen::Vector3d(qq[0], qq[1], qq[2]);
    }
    mean /= static_cast<double>(k);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (size_t j = 0; j < k; ++j) {
      const auto qq = point(cand[j].second);
      const Eigen::Vector3d d = Eigen::Vector3d(qq[0], qq[1], qq[2]) - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(k);
    if (cov.trace() <= 0) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d n = eig.eigenvectors().col(0);  // eigenvalues ascending
    if (n.dot(Eigen::Vector3d(pp[0], pp[1], pp[2])) > 0) n = -n;
    for (int c = 0; c < 3; ++c)
      out[c * nq + i] = static_cast<float>(n[c]);
  }
  return out;
}

}  // namespace pvn3d::kernels
