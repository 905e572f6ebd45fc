// 1x1 convolutions (Conv1d / Conv2d with kernel 1, BatchNorm folded in) as GEMM nodes, the way
// the point branch, DenseFusion and the heads use them: with the output written into a slice of a
// concatenation, with a bias computed on the device, and as PointNet++ shared MLPs.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "host/weights.h"
#include "runtime/graph.h"

namespace pvn3d {

// y = act(W x + b), W [out, in] row-major, b [out]; writes `into` (a declared [out, ...] tensor or
// view) when it is valid. Constants are "<name>.weight" and "<name>.bias".
TensorId add_conv1x1(Graph& g, const std::string& name, TensorId x, std::span<const float> w,
                     std::span<const float> b, int64_t out, int64_t in, bool relu,
                     TensorId into = {});

// y = act(W x + bias) with `bias` a device tensor of gemm_padded_rows(out) values (e.g. computed
// from a global feature), W as above.
TensorId add_conv1x1_device_bias(Graph& g, const std::string& name, TensorId x,
                                 std::span<const float> w, int64_t out, int64_t in, TensorId bias,
                                 bool relu);

// PointNet++ SharedMLP with bn = True: every layer a 1x1 conv without bias, BatchNorm and ReLU,
// keys "<prefix>.layer<l>.conv.weight" [out, in, 1, 1] and "<prefix>.layer<l>.normlayer.bn.*".
// The last layer writes `into` when it is valid.
TensorId add_shared_mlp(Graph& g, const WeightStore& weights, const std::string& prefix, TensorId x,
                        int64_t in, const std::vector<int>& widths, TensorId into = {});

}  // namespace pvn3d
