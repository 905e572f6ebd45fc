// The RGB branch of PVN3D (ResNet34 -> PSP -> three upsampling blocks -> `final`) as graph nodes,
// built from a NetworkConfig and read from a WeightStore by the official state_dict keys
// (docs/pvn3d-notes.md section 4.1). BatchNorms are folded into the convolutions
// before them; dropout is the identity; final_seg and the classifier are never built.
//
//   image [3, H, W], unnormalised 0..255 colours
//   cnn.feats.conv1 (7x7 s2 + BN + ReLU) -> cnn.feats.maxpool (3x3 s2 p1)
//   cnn.feats.layer1..4 (BasicBlocks; layer2 stride 2, layer3/4 stride 1, NOT dilated) -> H/8
//   cnn.psp.stages.i.{pool,conv,up} write their slices of cnn.psp.cat, layer4 writes the last one
//   cnn.psp.bottleneck (1x1 + bias + ReLU)
//   cnn.up_k.{upsample (x2, align_corners), conv (3x3 + bias + BN + PReLU)}, k = 1..3  -> H x W
//   cnn.final (1x1 + bias, no activation)
//
// The per-pixel embedding is 128 x 480 x 640 floats at full size (157 MB), more than one storage
// binding covers on lavapipe (128 MiB), and PVN3D only ever reads it at the N sampled pixels. So
// the full-size network uses build_rgb_branch_at_points: gather up_3's 64-channel output at
// `choose`, then run `final` as a GEMM over the N points, which is exactly the same computation
// because `final` is a 1x1 convolution.
#pragma once

#include <string>
#include <vector>

#include "host/network_config.h"
#include "host/weights.h"
#include "kernels/conv2d.h"
#include "runtime/graph.h"

namespace pvn3d {

// One convolution of the branch, as built (for profiles: its nodes are `name` itself or
// `name/...`).
struct RgbConvLayer {
  std::string name;
  kernels::Conv2dParams params;
  int64_t out_h = 0, out_w = 0;
  kernels::ConvAlgorithm algorithm = kernels::ConvAlgorithm::kAuto;
};

struct RgbBranchOptions {
  kernels::Conv2dOptions conv;  // how every convolution is computed
  // When set, every convolution built is appended here.
  std::vector<RgbConvLayer>* layers = nullptr;
};

// Everything up to and including up_3: [psp.up[2], H, W]. `image` must be f32 or f16 [3, H, W]
// with the configuration's H and W; the features keep its dtype. Throws GraphError (or
// std::invalid_argument for missing or misshapen weights, naming the key).
TensorId build_rgb_features(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                            TensorId image, const RgbBranchOptions& options = {});

// `final` (1x1 conv up[2] -> embedding + bias, no activation) over features [up[2], ...]: the
// pixels of an image or the N gathered points. Returns [embedding, ...].
TensorId add_rgb_final(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                       TensorId features, const RgbBranchOptions& options = {});

// The per-pixel embedding [embedding, H, W] = final(features). At 480 x 640 it does not fit one
// storage binding on lavapipe; use build_rgb_branch_at_points there.
TensorId build_rgb_branch(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                          TensorId image, const RgbBranchOptions& options = {});

// The embedding at N pixels: `choose` is i32 [N], flat indices y * W + x into the image (the
// official `choose`). Returns [embedding, N], equal to gathering build_rgb_branch's output at
// `choose`. An index outside the image gives final's bias (its features are zeros). `into`, when
// valid, is the declared [embedding, N] tensor or view `final` writes (DenseFusion's input slot).
TensorId build_rgb_branch_at_points(Graph& g, const NetworkConfig& config,
                                    const WeightStore& weights, TensorId image, TensorId choose,
                                    const RgbBranchOptions& options = {}, TensorId into = {});

}  // namespace pvn3d
