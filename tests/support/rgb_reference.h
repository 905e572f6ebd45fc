// The RGB branch composed from the kernels' CPU references, step by step as PyTorch runs it:
// each convolution unfused, then its BatchNorm applied with the running statistics (not folded
// into the weights), then the residual add and the activation; concatenation and dropout
// (identity) done on the host. It shares no code with host/rgb_branch.cpp beyond the per-op
// references and the WeightStore.
#pragma once

#include <span>
#include <vector>

#include "host/network_config.h"
#include "host/weights.h"

namespace pvn3d::test {

struct RgbReference {
  std::vector<float> features;   // up_3's output [psp.up[2], H, W]
  std::vector<float> embedding;  // final's output [psp.embedding, H, W]
};

// `image` is [3, H, W] with the configuration's H and W.
RgbReference rgb_branch_reference(const NetworkConfig& config, const WeightStore& weights,
                                  std::span<const float> image);

// `weights` with every BatchNorm's running statistics of the RGB branch replaced by the batch
// statistics of its input when the branch runs on `image`, then perturbed (mean +- 0.2 sigma,
// variance x 0.7..1.3), as docs/developing.md "Test weights" says: drawn statistics compound over
// the ~40 layers into activations in the hundreds, where a dropped term hides; calibrated ones
// keep every layer's output near unit scale.
WeightStore calibrate_rgb_batchnorm(const NetworkConfig& config, const WeightStore& weights,
                                    std::span<const float> image, uint32_t seed);

}  // namespace pvn3d::test
