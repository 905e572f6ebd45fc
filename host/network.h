// The whole PVN3D network as one graph: the RGB branch evaluated at the N sampled pixels, the
// point branch, DenseFusion and the three heads (docs/pvn3d-notes.md section 4), from a
// NetworkConfig and weights by their official keys.
//
//   rgb    [3, H, W] f32, colours 0..255 in the model's channel order, not normalised
//   cloud  [3 + input_features, N] f32: x, y, z (m), colours 0..255, nx, ny, nz
//   choose [N] i32: flat pixel index v * W + u of each point
//   -> seg [num_classes, N] logits, kp [3 K, N] offsets (channel k * 3 + c), ctr [3, N] offsets
//
// The RGB embedding and the point feature are written straight into their rows of DenseFusion's
// input; nothing is copied between the branches.
#pragma once

#include "host/fusion_heads.h"
#include "host/network_config.h"
#include "host/point_branch.h"
#include "host/rgb_branch.h"
#include "host/weights.h"
#include "kernels/precision.h"
#include "runtime/context.h"
#include "runtime/graph.h"

namespace pvn3d {

struct NetworkOptions {
  RgbBranchOptions rgb;
  PointBranchOptions points;
  GlobalFeature global = GlobalFeature::kFoldIntoHeads;
  // The features' dtype between the inputs and the heads: f32, or f16 (fp16 storage, fp32
  // arithmetic; kernels/precision.h) after converting the image and the point features. The heads'
  // outputs are f32 either way.
  DType features = DType::kF32;
};

// The default options with `ctx`'s variant overrides applied (its "conv" entry becomes the
// preferred convolution algorithm) and `precision` resolved for its device.
NetworkOptions network_options_for(const Context& ctx,
                                   kernels::Precision precision = kernels::Precision::kFp32);

struct NetworkTensors {
  TensorId rgb_emb;  // [embedding, N]: the RGB branch at `choose`
  PointBranch points;
  FusionOutput fusion;
  Heads heads;
};

// `rgb`, `cloud` and `choose` are tensors of `g` (inputs, or outputs of preprocessing nodes) with
// the shapes above for `config`. Throws GraphError or std::invalid_argument naming the tensor,
// node or weight at fault.
NetworkTensors build_network(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                             TensorId rgb, TensorId cloud, TensorId choose,
                             const NetworkOptions& options = {});

}  // namespace pvn3d
