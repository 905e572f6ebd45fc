#include "tests/support/knn_reference.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <map>
#include <utility>

#include "kernels/mean_shift.h"

namespace pvn3d::test {

namespace {

// The cloud's distinct pixels, as nanoflann's dataset adaptor sees them.
struct CloudAdaptor {
  std::span<const float> xyz;
  int64_t pixels = 0;
  std::vector<int64_t> points;  // pixel of each point
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return xyz[dim * pixels + points[i]]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                                 CloudAdaptor, 3, uint32_t>;

}  // namespace

ExactNormals knn_normals_exact(std::span<const float> xyz, std::span<const int32_t> queries,
                               int64_t height, int64_t width,
                               const kernels::KnnNormalsOptions& options) {
  const int64_t pixels = height * width;
  const int64_t nq = static_cast<int64_t>(queries.size());
  auto valid = [&](int64_t q) { return xyz[2 * pixels + q] > 0; };
  CloudAdaptor cloud{xyz, pixels, {}};
  std::vector<int> copies(pixels, 0);
  if (options.sampled) {
    for (int32_t q : queries)
      if (valid(q) && copies[q]++ == 0) cloud.points.push_back(q);
  } else {
    for (int64_t q = 0; q < pixels; ++q)
      if (valid(q)) {
        cloud.points.push_back(q);
        copies[q] = 1;
      }
  }
  ExactNormals out{std::vector<float>(3 * nq, 0.0f), std::vector<std::vector<int64_t>>(nq)};
  if (cloud.points.empty()) return out;
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const size_t k = static_cast<size_t>(options.k);
  std::vector<uint32_t> idx(k);
  std::vector<float> dist(k);
  std::vector<std::pair<uint32_t, float>> within;
  std::vector<std::pair<float, int64_t>> ranked;
  for (int64_t i = 0; i < nq; ++i) {
    const int64_t p = queries[i];
    if (!valid(p)) continue;
    const float pt[3] = {xyz[p], xyz[pixels + p], xyz[2 * pixels + p]};
    // K distinct points hold at least K neighbours with their repeats, so the K-th distance is
    // a radius that holds the answer.
    const size_t found = tree.knnSearch(pt, k, idx.data(), dist.data());
    float radius = 0;
    for (size_t j = 0; j < found; ++j)
      radius = std::max(radius, dist[j]);
    tree.radiusSearch(pt, radius * (1 + 1e-4f) + 1e-30f, within,
                      nanoflann::SearchParams(32, 0, false));
    ranked.clear();
    for (const auto& w : within) {
      const int64_t q = cloud.points[w.first];
      const float qq[3] = {xyz[q], xyz[pixels + q], xyz[2 * pixels + q]};
      const float d = kernels::distance2_f32(pt, qq);
      for (int c = 0; c < copies[q]; ++c)
        ranked.emplace_back(d, q);
    }
    const size_t take = std::min(k, ranked.size());
    std::partial_sort(ranked.begin(), ranked.begin() + take, ranked.end());
    std::vector<int64_t>& nearest = out.neighbours[i];
    nearest.resize(take);
    for (size_t j = 0; j < take; ++j)
      nearest[j] = ranked[j].second;
    const auto n = kernels::pca_normal(xyz, pixels, p, nearest);
    for (int c = 0; c < 3; ++c)
      out.normals[c * nq + i] = n[c];
  }
  return out;
}

}  // namespace pvn3d::test
