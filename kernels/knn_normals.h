// knn_normals: per-point normals as PCL's NormalEstimation with setKSearch(50) computes them for
// PVN3D (docs/pvn3d-notes.md section 3.4): PCA of the K nearest neighbours in 3-D (the point
// included), the two-pass covariance, the eigenvector of the smallest eigenvalue, flipped toward
// the camera (n . p <= 0); 0 where there are fewer than 3 neighbours or they all coincide (PCL's
// NaN, PVN3D's 0).
//
// Normals are computed for a list of query pixels (the sampled points: the only normals PVN3D
// keeps). Full cloud (YCB): the neighbours are every valid pixel of the point image. Sampled
// (LineMOD): the neighbours are the query points themselves, every copy of a pixel that
// wrap-padding sampled more than once included. Either way the op builds a spatial structure of
// the cloud on the device (shaders/include/knn_grid.glsl: leaves of image tiles with their points
// and a quadtree of bounding boxes) and every query walks it, skipping only boxes provably farther
// than its K-th neighbour: the result is the brute force's at any frame size, range and scene,
// ties included (shaders/knn_normals.comp).
//
// On a device with a loop budget (DeviceInfo::loop_budget: lavapipe before Mesa 25) the walk is
// split over as many dispatches as the longest walk the structure allows can need, each within
// the budget for any input, with the walk's state saved between them; one dispatch elsewhere.
//
// Inputs: xyz [3, H, W] f32 (z > 0: valid), queries [Q] i32 (pixel indices; one outside the image
//         gets a zero normal).
// Outputs: 0 normals [3, Q] f32 (zeros for a query pixel without depth)
//          1 stats [4] i32: searches that did not finish within the dispatches recorded (0 by
//            construction: FrameInfo::approximate_normals reports it), the most walk iterations
//            any search took, the searches that needed more than one dispatch, the search
//            dispatches recorded.
//          2.. scratch: member [H W] i32 (sampled) or [1], leaf counts and offsets [leaves] i32,
//            scan sums, entries [E, 4] f32, boxes [2 nodes, 4] f32, state [Q (1 + words)] i32.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

struct KnnNormalsOptions {
  int k = 50;
  bool sampled = false;  // neighbours among the queries (LineMOD), not the full cloud (YCB)
  // Leaf side in pixels, a power of two from 4 to 32; 0 chooses (4 for the full cloud, about
  // 10 sampled points per leaf for the sampled one).
  int tile = 0;
  // Loop iterations a SIMD group may run per dispatch: -1 the device's (DeviceInfo::loop_budget),
  // 0 none, otherwise that many (tests force small budgets to exercise the resumed walk).
  int64_t loop_budget = -1;
};

// The sizes of the structure and of the split walk, for infer(), record() and the benches.
struct KnnPlan {
  int tile_shift = 2;
  int64_t leaves_x = 0, leaves_y = 0, leaves = 0;
  int top = 0;                // levels 0..top, the top one node
  std::vector<int64_t> base;  // first node of each level
  int64_t nodes = 0;
  int64_t entries = 0;                // capacity: H W (full cloud) or Q (sampled)
  int64_t entries_per_iteration = 4;  // offered per walk iteration
  int64_t longest_walk = 0;           // loop iterations of a walk that visits everything
  int64_t budget = 0;                 // walk iterations per dispatch (0: unbounded)
  int passes = 1;                     // search dispatches
};

KnnPlan plan_knn_normals(int64_t height, int64_t width, int64_t queries,
                         const KnnNormalsOptions& options, uint32_t device_loop_budget);

class KnnNormalsOp : public Op {
 public:
  explicit KnnNormalsOp(KnnNormalsOptions options);
  std::string type() const override { return "knn_normals"; }
  size_t num_outputs() const override { return 9; }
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
                        const KnnNormalsOptions& options);

// Brute force: every query against every point of the cloud, sorted by (float |p - q|^2,
// pixel), double PCA (pca_normal). Returns [3, Q].
std::vector<float> knn_normals_reference(std::span<const float> xyz,
                                         std::span<const int32_t> queries, int64_t height,
                                         int64_t width, const KnnNormalsOptions& options);

// The normal PCA gives the neighbours of pixel `query` (indices into the [3, pixels] cloud, the
// query among them, repeats allowed), in double precision: the two-pass covariance, the
// eigenvector of the smallest eigenvalue (Eigen's self-adjoint solver), flipped toward the camera
// at the origin; zeros for fewer than 3 neighbours or a zero covariance.
std::array<float, 3> pca_normal(std::span<const float> xyz, int64_t pixels, int64_t query,
                                std::span<const int64_t> neighbours);

// All pixels 0..pixels-1, as queries.
std::vector<int32_t> all_pixels(int64_t pixels);

}  // namespace pvn3d::kernels
