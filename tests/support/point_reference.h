// The point branch, DenseFusion and the heads of PVN3D computed on the CPU the way the official
// PyTorch code does, composed from the kernels' CPU references: one ball query per radius, the
// concatenations as copies, BatchNorm applied as BatchNorm (not folded), the 1792-channel fused
// tensor built in full. The device graph (host/point_branch.h, host/fusion_heads.h) is checked
// against it.
#pragma once

#include <cstdint>
#include <vector>

#include "host/network_config.h"
#include "host/weights.h"

namespace pvn3d::test {

struct PointNetworkReference {
  std::vector<std::vector<int32_t>> fps_idx;  // per SA level
  std::vector<float> point_features;          // [point_feature_channels, N]
  std::vector<float> fused;                   // [fused_channels, N]
  std::vector<float> seg, kp, ctr;            // [num_classes | 3K | 3, N]
};

// `cloud` is [3 + input_features, N], `rgb_emb` [rgb_feature_channels, N].
PointNetworkReference point_network_reference(const NetworkConfig& config,
                                              const WeightStore& weights,
                                              const std::vector<float>& cloud,
                                              const std::vector<float>& rgb_emb);

}  // namespace pvn3d::test
