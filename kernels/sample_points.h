// sample_points: PVN3D's choice of N points (docs/pvn3d-notes.md 3.5). The M valid pixels (z > 0
// in the point image) are ranked in raster order. M > N: a uniform random N-subset, kept in
// raster order; the randomness is an input, `order`, a permutation of 0..P-1 that the host draws
// (the first N entries below M name the subset; PVN3D shuffles a 0/1 mask with numpy, which this
// does not reproduce bit for bit, only in distribution). 0 < M <= N: every valid point, then
// again from the first ('wrap' padding). M < min_points: the frame has no result (info says so).
//
// Inputs: xyz [3, H, W] f32, order [H W] i32.
// Outputs: 0 choose [N] i32 flat pixel indices
//          1 member [H W] i32 how many times each pixel was taken
//          2 info [4] i32: M, 1 if M < min_points, N, min_points
//          3.. scratch
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

constexpr int kSampleInfoWords = 4;

class SamplePointsOp : public Op {
 public:
  SamplePointsOp(int64_t n, int min_points);
  std::string type() const override { return "sample_points"; }
  size_t num_outputs() const override { return 8; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t n_;
  int min_points_;
};

struct SampledPoints {
  TensorId choose, member, info;
};

SampledPoints add_sample_points(Graph& g, const std::string& name, TensorId xyz, TensorId order,
                                int64_t n, int min_points);

// A random permutation of 0..pixels-1 (std::mt19937 seeded with `seed`, Fisher-Yates).
std::vector<int32_t> random_sample_order(int64_t pixels, uint32_t seed);

struct SampledReference {
  std::vector<int32_t> choose, member, info;
};
SampledReference sample_points_reference(std::span<const float> xyz, std::span<const int32_t> order,
                                         int64_t n, int min_points);

}  // namespace pvn3d::kernels
