// knn_normals: per-point normals as PCL's NormalEstimation with setKSearch(50) computes them for
// PVN3D (spec 1.4): PCA of the K nearest neighbours (the point included), the two-pass
// covariance, the eigenvector of the smallest eigenvalue, flipped toward the camera (n . p <= 0);
// 0 where there are fewer than 3 neighbours or they all coincide (PCL's NaN, PVN3D's 0).
//
// The neighbour search uses the image as its spatial structure and proves each result exact (see
// shaders/knn_normals.comp): no brute force over ~300k points. Full cloud (YCB): every valid pixel
// of the point image. Sampled (LineMOD): the sampled points, with their multiplicities from
// sample_points (wrap-padding takes points more than once).
//
// Inputs: xyz [3, H, W] f32, member [H W] i32 (read only in sampled mode), camera [8] f32.
// Outputs: 0 normals [3, H, W] f32 (zeros where there is no point)
//          1 stats [4] i32: points whose search hit the radius limit before it was proven exact
//            (0 unless a point has fewer than K neighbours in a ~160-pixel window), the largest
//            window radius any search needed.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

struct KnnNormalsOptions {
  int k = 50;
  bool sampled = false;
  // Expected density of the cloud (points per pixel) for the first window: 1 for the full cloud,
  // N / (H W) for the sampled one.
  double density = 1.0;
};

class KnnNormalsOp : public Op {
 public:
  explicit KnnNormalsOp(KnnNormalsOptions options);
  std::string type() const override { return "knn_normals"; }
  size_t num_outputs() const override { return 2; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  KnnNormalsOptions options_;
};

struct Normals {
  TensorId normals, stats;
};

Normals add_knn_normals(Graph& g, const std::string& name, TensorId xyz, TensorId member,
                        TensorId camera, const KnnNormalsOptions& options);

// Brute force: every point against every point, sorted by (float |p - q|^2, pixel), double PCA
// (Eigen's self-adjoint solver).
std::vector<float> knn_normals_reference(std::span<const float> xyz,
                                         std::span<const int32_t> member, int64_t height,
                                         int64_t width, const KnnNormalsOptions& options);

}  // namespace pvn3d::kernels
