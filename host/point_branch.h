// The point branch of PVN3D: PointNet++ MSG (Pointnet2MSG with input_channels = 6, use_xyz) as a
// graph, from a NetworkConfig and weights by their official keys (docs/pvn3d-notes.md 4.2):
//   SA1..SA4: FPS -> one ball query for all radii -> per scale: group [relative xyz, features],
//             shared MLP (1x1 conv + folded BN + ReLU every layer), max over nsample -> scales
//             concatenated;
//   FP[3]..FP[0]: three_nn + inverse-distance interpolation onto the finer level, concatenated
//             with that level's features ([interpolated, skip]), shared MLP.
// The input is the 9 x N cloud [x, y, z, r, g, b (0-255), nx, ny, nz]; xyz is a view of its first
// three rows and the features of the other six.
//
// Memory layout: every concatenation is one declared tensor whose producers write their rows
// through views (an SA level's max writes straight into the rows of the FP concatenation that
// uses it as the skip), so nothing is copied except FP[0]'s skip, the raw features, which live in
// the graph input and are copied once (6 x N floats). Views need byte offsets aligned to the
// device (16 B on lavapipe, at most 256 B on any Vulkan device); they are when N and every SA
// npoint are multiples of 4 (of 64 for 256-byte devices), as in the full and tiny configurations.
// The plan refuses, naming the view, where they are not.
#pragma once

#include <string>
#include <vector>

#include "host/network_config.h"
#include "host/weights.h"
#include "kernels/ball_query.h"
#include "kernels/furthest_point_sample.h"
#include "runtime/graph.h"

namespace pvn3d {

struct PointBranchOptions {
  kernels::FpsOptions fps;  // variant and workgroup shape of every SA level's FPS
  kernels::BallQueryVariant ball_query = kernels::BallQueryVariant::kAuto;
  // The dtype the point features are kept in (f16 in fp16 plans); coordinates stay f32.
  DType features = DType::kF32;
};

struct PointBranch {
  TensorId features;                  // [point_feature_channels, N]: FP[0]'s output
  std::vector<TensorId> fps_idx;      // per SA level: [npoint] i32
  std::vector<TensorId> centres;      // per SA level: [3, npoint] (l_xyz[1..4])
  std::vector<TensorId> sa_features;  // per SA level: [out_channels, npoint] (l_features[1..4])
  std::vector<TensorId> ball_idx;     // per SA level: [npoint, sum nsample] i32, scales in order
  std::vector<TensorId> fp_features;  // FP_modules[i]'s output at index i ([0] = `features`)
};

// `cloud` is [3 + input_features, num_points] f32. `into`, when valid, is a declared tensor or
// view of [point_feature_channels, num_points] that FP[0]'s last layer writes (DenseFusion's
// input slot). Node names follow the official modules: "pointnet2.SA_modules.0.mlps.1.layer2".
PointBranch add_point_branch(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                             TensorId cloud, TensorId into = {}, PointBranchOptions options = {});

}  // namespace pvn3d
