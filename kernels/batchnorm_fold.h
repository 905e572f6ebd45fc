// Folding an inference-mode BatchNorm into the convolution before it:
//   BN(conv(x)) = scale * (W x + b - mean) + beta, scale = gamma / sqrt(var + eps)
//              = (scale * W) x + (scale * (b - mean) + beta).
#pragma once

#include <span>
#include <string>
#include <vector>

namespace pvn3d::kernels {

struct BatchNormParams {
  std::span<const float> gamma;  // weight
  std::span<const float> beta;   // bias
  std::span<const float> mean;   // running_mean
  std::span<const float> var;    // running_var
  float eps = 1e-5f;
};

// `w` holds C_out rows of equal length (a conv weight of any kernel size, flattened); `b` is the
// conv bias, or empty for a conv without one (it is created). Throws std::invalid_argument naming
// `name` and the parameter when sizes disagree or a variance is negative or not finite.
void fold_batchnorm(std::vector<float>& w, std::vector<float>& b, const BatchNormParams& bn,
                    const std::string& name);

}  // namespace pvn3d::kernels
