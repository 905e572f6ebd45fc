// Ball query (PointNet++ `ball_query`): for each centre, the indices of the first nsample points
// in index order whose squared distance is < radius^2, padded with the first hit (semantics in
// shaders/ball_query.comp). One op answers up to four radii over the same centres in one scan;
// the result is one i32 tensor [npoint, sum of nsample], scale s in columns [offset_s, offset_s +
// nsample_s) (offsets in the order given). group_points reads one scale's columns.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

struct BallQueryScale {
  float radius = 0;
  int64_t nsample = 0;
};

constexpr size_t kBallQueryMaxScales = 4;

class BallQueryOp : public Op {
 public:
  explicit BallQueryOp(std::vector<BallQueryScale> scales);
  std::string type() const override { return "ball_query"; }
  // Inputs: xyz [3, N], centres [3, npoint]. Output: idx [npoint, sum nsample] i32.
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  std::vector<BallQueryScale> scales_;
  int64_t total_ = 0;
};

// Column offset of each scale in the output row.
std::vector<int64_t> ball_query_offsets(std::span<const BallQueryScale> scales);

TensorId add_ball_query(Graph& g, const std::string& name, TensorId xyz, TensorId centres,
                        std::vector<BallQueryScale> scales);

// CPU reference, same layout: [npoint, sum nsample].
std::vector<int32_t> ball_query_reference(std::span<const float> xyz, int64_t n,
                                          std::span<const float> centres, int64_t npoint,
                                          std::span<const BallQueryScale> scales);

}  // namespace pvn3d::kernels
