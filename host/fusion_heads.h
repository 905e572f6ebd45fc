// DenseFusion and the three heads of PVN3D (docs/pvn3d-notes.md 4.4, 4.5), from a NetworkConfig and
// weights by their official keys.
//
// DenseFusion(rgb_emb [C_rgb, N], point_emb [C_pt, N]):
//   feat_1 = [rgb_emb, point_emb]; feat_2 = [relu(conv2_rgb rgb_emb), relu(conv2_cld point_emb)];
//   global = mean over all N points of relu(conv4 relu(conv3 feat_1));
//   fused = [feat_1, feat_2, global repeated over N] (1792 channels in the full network).
// Heads, each Conv1d(no bias) + BN + ReLU x 3 then Conv1d with bias: M_S -> seg logits
// [n_cls, N], M_K -> keypoint offsets [3 K, N] (channel k * 3 + c), M_C -> centre offsets [3, N].
//
// The global feature is the same at every point, so a head's first layer splits exactly:
// W [feat_1, feat_2, global] + b = W_pp [feat_1, feat_2] + (W_g global + b). kFoldIntoHeads
// computes the bracket once per frame as a device-side bias and never materialises the repeated
// rows: 1024 of the 1792 input channels of the three widest GEMMs drop out (~57 % of the heads'
// first-layer FLOPs). kBroadcast builds the 1792-channel tensor as the official code does. Both
// give the same result up to float rounding (tests compare both with the CPU reference).
//
// The heads' first layers read the same input: add_heads stacks them into GEMMs ("heads.<names>.0")
// as far as one storage binding allows, and each head continues from its rows of the output.
//
// Layout: the fused tensor is declared before the branches that feed it (declare_fusion_input), so
// the RGB branch and the point branch write their embeddings straight into its rows; conv2_rgb,
// conv2_cld and (kBroadcast) the repeated global feature write theirs the same way. No copies.
#pragma once

#include <string>

#include "host/network_config.h"
#include "host/weights.h"
#include "runtime/graph.h"

namespace pvn3d {

enum class GlobalFeature { kFoldIntoHeads, kBroadcast };

struct FusionInput {
  GlobalFeature mode = GlobalFeature::kFoldIntoHeads;
  TensorId fused;      // [C_rgb + C_pt + 2 conv2 (+ conv4 when kBroadcast), N]
  TensorId rgb_emb;    // rows [0, C_rgb): where the RGB branch writes its per-point embedding
  TensorId point_emb;  // rows [C_rgb, C_rgb + C_pt): where the point branch writes
};

// Declares the fused tensor "rgbd_feat.fused" and the two embedding slots.
// `features`: the dtype of the fused tensor (f32, or f16 in fp16 plans); the branches must write
// their embeddings in it.
FusionInput declare_fusion_input(Graph& g, const NetworkConfig& config, GlobalFeature mode,
                                 DType features = DType::kF32);

struct FusionOutput {
  GlobalFeature mode = GlobalFeature::kFoldIntoHeads;
  TensorId per_point;  // [feat_1, feat_2]: [C_rgb + C_pt + 2 conv2, N]
  TensorId global;     // [conv4, 1]
  TensorId fused;      // kBroadcast: the full [fused_channels, N]; invalid otherwise
};

// The DenseFusion nodes ("rgbd_feat.*"); both slots of `input` must have been written by then.
FusionOutput add_dense_fusion(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                              const FusionInput& input);

struct Heads {
  TensorId seg;  // [num_classes, N] logits
  TensorId kp;   // [3 num_keypoints, N], channel k * 3 + c
  TensorId ctr;  // [3, N]
};

Heads add_heads(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                const FusionOutput& fusion);

}  // namespace pvn3d
