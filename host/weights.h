// Network weights by their official PyTorch state_dict keys (docs/pvn3d-notes.md 5.3), e.g.
// "cnn.model.feats.layer3.0.conv1.weight" [256, 128, 3, 3]. The graph builders read weights from
// a WeightStore by these names, so a converted checkpoint, a model file and random test weights
// all feed the same code.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "host/network_config.h"

namespace pvn3d {

enum class WeightKind {
  kConvWeight,  // conv / linear weight; fan_in = in_channels x kernel area
  kBias,
  kBnGamma,
  kBnBeta,
  kBnMean,
  kBnVar,
  kPrelu,
};

struct WeightSpec {
  std::string key;
  std::vector<int64_t> shape;
  WeightKind kind = WeightKind::kConvWeight;
  bool used = true;    // false: in the official checkpoint but never read at inference (fc, ...)
  int64_t fan_in = 0;  // kConvWeight only
};

// Every float tensor of the official state_dict for `config`, in the official order. BatchNorm's
// num_batches_tracked (int64, unused) is left out.
std::vector<WeightSpec> expected_weights(const NetworkConfig& config);

struct WeightTensor {
  std::vector<int64_t> shape;
  std::vector<float> data;
};

std::string shape_string(const std::vector<int64_t>& shape);

class WeightStore {
 public:
  // Throws std::invalid_argument when the data size does not match the shape.
  void put(const std::string& key, std::vector<int64_t> shape, std::vector<float> data);
  bool has(const std::string& key) const { return tensors_.count(key) != 0; }
  // The tensor `key`, which must have `shape`; throws std::invalid_argument naming the key and
  // both shapes otherwise, or that it is missing.
  const WeightTensor& get(const std::string& key, const std::vector<int64_t>& shape) const;
  std::span<const float> values(const std::string& key, const std::vector<int64_t>& shape) const {
    return get(key, shape).data;
  }
  const std::map<std::string, WeightTensor>& tensors() const { return tensors_; }
  // Every problem against `specs`, one line each: missing keys, wrong shapes, unexpected keys
  // (including official keys never used at inference), non-finite values. Empty when it fits.
  std::vector<std::string> mismatches(const std::vector<WeightSpec>& specs) const;

 private:
  std::map<std::string, WeightTensor> tensors_;
};

// Random weights for every used key of `config`, deterministic from `seed`: conv weights
// U(+-sqrt(3 / fan_in)), biases U(+-0.1), BN gamma U(0.8, 1.2), beta and mean U(+-0.1), var
// U(0.5, 1.5), PReLU U(0.1, 0.3). Every value non-zero in distribution, so a dropped term shows.
WeightStore random_weights(const NetworkConfig& config, uint32_t seed);

// A convolution with the BatchNorm after it folded in (kernels/batchnorm_fold.h): weight keeps
// the conv's layout [out, in, (kh, kw)] flattened, bias has `out` values.
struct FoldedConv {
  std::vector<float> weight;
  std::vector<float> bias;
};

// Reads `<conv>.weight` (shape `weight_shape`), `<conv>.bias` when `has_bias`, and the BatchNorm
// `<bn>.{weight,bias,running_mean,running_var}`; `bn` empty means no BatchNorm.
FoldedConv fold_conv(const WeightStore& store, const std::string& conv,
                     const std::vector<int64_t>& weight_shape, bool has_bias,
                     const std::string& bn);

}  // namespace pvn3d
