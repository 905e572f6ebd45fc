// Ball query (PointNet++ `ball_query`): for each centre, the indices of the first nsample points
// in index order whose squared distance is < radius^2, padded with the first hit (semantics in
// shaders/ball_query.comp). One op answers up to four radii over the same centres in one scan;
// the result is one i32 tensor [npoint, sum of nsample], scale s in columns [offset_s, offset_s +
// nsample_s) (offsets in the order given). group_points reads one scale's columns.
//
// The op first computes the bounding box of every block of kBallQueryBlock consecutive points
// (shaders/ball_query_bounds.comp, its second output) and the scan skips the blocks that no radius
// reaches, conservatively, so the indices are exactly those of a full scan.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/enum_names.h"
#include "runtime/graph.h"

namespace pvn3d::kernels {

struct BallQueryScale {
  float radius = 0;
  int64_t nsample = 0;
};

constexpr size_t kBallQueryMaxScales = 4;
constexpr int64_t kBallQueryBlock = 32;

// Two implementations, identical results (bench/RESULTS.md, "point branch", has the numbers):
//   kSubgroup (shaders/ball_query_subgroup.comp): a subgroup per centre, hits ordered by ballot;
//     needs subgroup ballot in compute shaders. Auto picks it where the device has that.
//   kInvocation (shaders/ball_query.comp): an invocation per centre, for any device.
enum class BallQueryVariant { kAuto, kInvocation, kSubgroup };
inline constexpr EnumName<BallQueryVariant> kBallQueryVariantNames[] = {
    {BallQueryVariant::kAuto, "auto"},
    {BallQueryVariant::kInvocation, "invocation"},
    {BallQueryVariant::kSubgroup, "subgroup"}};

const char* ball_query_variant_name(BallQueryVariant v);
// Throws std::invalid_argument listing the valid names.
BallQueryVariant parse_ball_query_variant(const std::string& name);

class BallQueryOp : public Op {
 public:
  explicit BallQueryOp(std::vector<BallQueryScale> scales,
                       BallQueryVariant variant = BallQueryVariant::kAuto);
  std::string type() const override { return "ball_query"; }
  // Inputs: xyz [3, N], centres [3, npoint]. Outputs: idx [npoint, sum nsample] i32, and the
  // block bounds [ceil(N / kBallQueryBlock), 8] (min x, y, z, 0, max x, y, z, 0).
  size_t num_outputs() const override { return 2; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  std::vector<BallQueryScale> scales_;
  BallQueryVariant variant_;
  int64_t total_ = 0;
};

// Column offset of each scale in the output row.
std::vector<int64_t> ball_query_offsets(std::span<const BallQueryScale> scales);

TensorId add_ball_query(Graph& g, const std::string& name, TensorId xyz, TensorId centres,
                        std::vector<BallQueryScale> scales,
                        BallQueryVariant variant = BallQueryVariant::kAuto);

// CPU references: the block bounds [blocks, 8]; the indices, same layout as the op: [npoint, sum
// nsample], from a plain scan of every point.
std::vector<float> ball_query_bounds_reference(std::span<const float> xyz, int64_t n);
std::vector<int32_t> ball_query_reference(std::span<const float> xyz, int64_t n,
                                          std::span<const float> centres, int64_t npoint,
                                          std::span<const BallQueryScale> scales);

}  // namespace pvn3d::kernels
