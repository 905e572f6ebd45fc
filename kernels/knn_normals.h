// knn_normals: per-point normals as PCL's NormalEstimation with setKSearch(50) computes them for
// PVN3D (docs/pvn3d-notes.md 3.4): PCA of the K nearest neighbours (the point included), two-pass
// covariance, the eigenvector of the smallest eigenvalue, flipped toward the camera (n . p <= 0);
// 0 where there are fewer than 3 neighbours or they all coincide (PCL's NaN, PVN3D's 0).
//
// Normals are computed for a list of query pixels (the sampled points: the only normals PVN3D
// keeps). Full cloud (YCB): the neighbours are every valid pixel of the point image, found by a
// window search that uses the image as its spatial structure and proves each result exact (see
// shaders/knn_normals.comp), not a brute force over ~300k points. Sampled (LineMOD): the
// neighbours are the query points themselves, duplicates of wrap-padding included: the same
// window search over the sampled pixels, falling back to brute force over the N points for a
// search the radius limit stops before it is proven exact.
//
// Inputs: xyz [3, H, W] f32, queries [Q] i32 (pixel indices), member [H W] i32 (sampled mode:
//         how often each pixel is in the sampled cloud, sample_points' output; unused
//         otherwise), camera [8] f32.
// Outputs: 0 normals [3, Q] f32 (zeros for a query pixel without depth)
//          1 stats [4] i32: full-cloud searches that hit the radius limit before they were proven
//            exact (0 unless a point has too few neighbours within ~40 pixels on lavapipe), the
//            largest window radius any search needed.
//          2 candidates [Q, 4] f32, scratch (the sampled cloud as texels)
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

struct KnnNormalsOptions {
  int k = 50;
  bool sampled = false;  // neighbours among the queries (LineMOD), not the full cloud (YCB)
};

class KnnNormalsOp : public Op {
 public:
  explicit KnnNormalsOp(KnnNormalsOptions options);
  std::string type() const override { return "knn_normals"; }
  size_t num_outputs() const override { return 3; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  KnnNormalsOptions options_;
};

struct Normals {
  TensorId normals, stats;
};

Normals add_knn_normals(Graph& g, const std::string& name, TensorId xyz, TensorId queries,
                        TensorId member, TensorId camera, const KnnNormalsOptions& options);

// Brute force: every query against every point of the cloud, sorted by (float |p - q|^2,
// pixel), double PCA (Eigen's self-adjoint solver). Returns [3, Q].
std::vector<float> knn_normals_reference(std::span<const float> xyz,
                                         std::span<const int32_t> queries, int64_t height,
                                         int64_t width, const KnnNormalsOptions& options);

// All pixels 0..pixels-1, as queries.
std::vector<int32_t> all_pixels(int64_t pixels);

}  // namespace pvn3d::kernels
