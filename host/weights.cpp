#include "host/weights.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "kernels/batchnorm_fold.h"

namespace pvn3d {

namespace {

int64_t numel(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape)
    n *= d;
  return n;
}

// Builds the spec list in the official order; one method per module family.
class SpecBuilder {
 public:
  std::vector<WeightSpec> specs;

  void conv(const std::string& prefix, std::vector<int64_t> shape, bool bias, bool used = true) {
    int64_t fan_in = 1;
    for (size_t i = 1; i < shape.size(); ++i)
      fan_in *= shape[i];
    const int64_t out = shape[0];
    specs.push_back({prefix + ".weight", std::move(shape), WeightKind::kConvWeight, used, fan_in});
    if (bias) specs.push_back({prefix + ".bias", {out}, WeightKind::kBias, used, 0});
  }
  void bn(const std::string& prefix, int64_t c) {
    specs.push_back({prefix + ".weight", {c}, WeightKind::kBnGamma, true, 0});
    specs.push_back({prefix + ".bias", {c}, WeightKind::kBnBeta, true, 0});
    specs.push_back({prefix + ".running_mean", {c}, WeightKind::kBnMean, true, 0});
    specs.push_back({prefix + ".running_var", {c}, WeightKind::kBnVar, true, 0});
  }
  void prelu(const std::string& key) { specs.push_back({key, {1}, WeightKind::kPrelu, true, 0}); }
};

void resnet(SpecBuilder& b, const NetworkConfig& c) {
  const std::string f = "cnn.model.feats.";
  b.conv(f + "conv1", {c.resnet.stem, 3, 7, 7}, false);
  b.bn(f + "bn1", c.resnet.stem);
  int64_t in = c.resnet.stem;
  const int strides[4] = {1, 2, 1, 1};
  for (int l = 0; l < 4; ++l) {
    const int64_t w = c.resnet.widths[l];
    for (int i = 0; i < c.resnet.blocks[l]; ++i) {
      const std::string p = f + "layer" + std::to_string(l + 1) + "." + std::to_string(i) + ".";
      const int64_t block_in = i == 0 ? in : w;
      b.conv(p + "conv1", {w, block_in, 3, 3}, false);
      b.bn(p + "bn1", w);
      b.conv(p + "conv2", {w, w, 3, 3}, false);
      b.bn(p + "bn2", w);
      if (i == 0 && (strides[l] != 1 || block_in != w)) {
        b.conv(p + "downsample.0", {w, block_in, 1, 1}, false);
        b.bn(p + "downsample.1", w);
      }
    }
    in = w;
  }
  b.conv(f + "fc", {1000, in}, true, false);
}

void psp(SpecBuilder& b, const NetworkConfig& c) {
  const std::string m = "cnn.model.";
  const int64_t feats = c.resnet.widths[3];
  for (size_t s = 0; s < c.psp.pool_sizes.size(); ++s)
    b.conv(m + "psp.stages." + std::to_string(s) + ".1", {feats, feats, 1, 1}, false);
  b.conv(m + "psp.bottleneck",
         {c.psp.bottleneck, feats * static_cast<int64_t>(c.psp.pool_sizes.size() + 1), 1, 1}, true);
  int64_t in = c.psp.bottleneck;
  for (int u = 0; u < 3; ++u) {
    const std::string p = m + "up_" + std::to_string(u + 1) + ".conv.";
    b.conv(p + "1", {c.psp.up[u], in, 3, 3}, true);
    b.bn(p + "2", c.psp.up[u]);
    b.prelu(p + "3.weight");
    in = c.psp.up[u];
  }
  b.conv(m + "final.0", {c.psp.embedding, in, 1, 1}, true);
  // final_seg and the classifier (Linear 256-256, ReLU, Linear 256-n) are never called, and the
  // official code builds them with PSPNet's default of 22 classes whatever the dataset.
  constexpr int64_t kPspDefaultClasses = 22;
  b.conv(m + "final_seg.0", {kPspDefaultClasses, in, 1, 1}, true, false);
  b.conv(m + "classifier.0", {256, 256}, true, false);
  b.conv(m + "classifier.2", {kPspDefaultClasses, 256}, true, false);
}

void shared_mlp(SpecBuilder& b, const std::string& prefix, int64_t in,
                const std::vector<int>& widths, bool conv2d) {
  for (size_t l = 0; l < widths.size(); ++l) {
    const std::string p = prefix + ".layer" + std::to_string(l);
    std::vector<int64_t> shape = {widths[l], in, 1};
    if (conv2d) shape.push_back(1);
    b.conv(p + ".conv", shape, false);
    b.bn(p + ".normlayer.bn", widths[l]);
    in = widths[l];
  }
}

void pointnet(SpecBuilder& b, const NetworkConfig& c) {
  const auto& pn = c.pointnet;
  int64_t features = pn.input_features;
  for (size_t i = 0; i < pn.sa.size(); ++i) {
    for (size_t s = 0; s < pn.sa[i].scales.size(); ++s)
      shared_mlp(b, "pointnet2.SA_modules." + std::to_string(i) + ".mlps." + std::to_string(s),
                 features + 3, pn.sa[i].scales[s].mlp, true);
    features = pn.sa[i].out_channels();
  }
  for (size_t i = 0; i < pn.fp.size(); ++i)
    shared_mlp(b, "pointnet2.FP_modules." + std::to_string(i) + ".mlp", pn.fp_in_channels(i),
               pn.fp[i], true);
}

void fusion(SpecBuilder& b, const NetworkConfig& c) {
  const int64_t rgb = c.rgb_feature_channels(), cld = c.point_feature_channels();
  b.conv("rgbd_feat.conv2_rgb", {c.fusion.conv2, rgb, 1}, true);
  b.conv("rgbd_feat.conv2_cld", {c.fusion.conv2, cld, 1}, true);
  b.conv("rgbd_feat.conv3", {c.fusion.conv3, rgb + cld, 1}, true);
  b.conv("rgbd_feat.conv4", {c.fusion.conv4, c.fusion.conv3, 1}, true);
}

void head(SpecBuilder& b, const std::string& name, int64_t in, const std::vector<int>& hidden,
          int64_t out) {
  for (size_t l = 0; l < hidden.size(); ++l) {
    const std::string p = name + "." + std::to_string(l);
    b.conv(p + ".conv", {hidden[l], in, 1}, false);
    b.bn(p + ".normlayer.bn", hidden[l]);
    in = hidden[l];
  }
  b.conv(name + "." + std::to_string(hidden.size()) + ".conv", {out, in, 1}, true);
}

}  // namespace

std::string shape_string(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i)
    s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::vector<WeightSpec> expected_weights(const NetworkConfig& c) {
  SpecBuilder b;
  resnet(b, c);
  psp(b, c);
  pointnet(b, c);
  fusion(b, c);
  const int64_t fused = c.fused_channels();
  head(b, "SEG_layer", fused, c.heads.seg, c.num_classes);
  head(b, "KpOF_layer", fused, c.heads.kp, int64_t{3} * c.num_keypoints);
  head(b, "CtrOf_layer", fused, c.heads.ctr, 3);
  return b.specs;
}

void WeightStore::put(const std::string& key, std::vector<int64_t> shape, std::vector<float> data) {
  if (numel(shape) != static_cast<int64_t>(data.size()))
    throw std::invalid_argument("weight '" + key + "' has shape " + shape_string(shape) + " but " +
                                std::to_string(data.size()) + " values");
  tensors_[key] = WeightTensor{std::move(shape), std::move(data)};
}

const WeightTensor& WeightStore::get(const std::string& key,
                                     const std::vector<int64_t>& shape) const {
  auto it = tensors_.find(key);
  if (it == tensors_.end()) throw std::invalid_argument("weight '" + key + "' is missing");
  if (it->second.shape != shape)
    throw std::invalid_argument("weight '" + key + "' is " + shape_string(it->second.shape) +
                                ", expected " + shape_string(shape));
  return it->second;
}

std::vector<std::string> WeightStore::mismatches(const std::vector<WeightSpec>& specs) const {
  std::vector<std::string> problems;
  std::map<std::string, const WeightSpec*> by_key;
  for (const auto& s : specs)
    by_key[s.key] = &s;
  for (const auto& s : specs) {
    auto it = tensors_.find(s.key);
    if (it == tensors_.end()) {
      if (s.used) problems.push_back("missing " + s.key + " " + shape_string(s.shape));
      continue;
    }
    if (!s.used) {
      problems.push_back("unexpected " + s.key + " (never used at inference; leave it out)");
      continue;
    }
    if (it->second.shape != s.shape) {
      problems.push_back("shape of " + s.key + " is " + shape_string(it->second.shape) +
                         ", expected " + shape_string(s.shape));
      continue;
    }
    for (float v : it->second.data) {
      if (!std::isfinite(v)) {
        problems.push_back(s.key + " holds a NaN or infinite value");
        break;
      }
    }
  }
  for (const auto& [key, t] : tensors_)
    if (!by_key.count(key)) problems.push_back("unexpected " + key + " " + shape_string(t.shape));
  return problems;
}

WeightStore random_weights(const NetworkConfig& config, uint32_t seed) {
  std::mt19937 rng(seed);
  WeightStore store;
  for (const WeightSpec& s : expected_weights(config)) {
    if (!s.used) continue;
    float lo = -0.1f, hi = 0.1f;
    switch (s.kind) {
      case WeightKind::kConvWeight:
        hi = std::sqrt(3.0f / static_cast<float>(s.fan_in));
        lo = -hi;
        break;
      case WeightKind::kBnGamma:
        lo = 0.8f, hi = 1.2f;
        break;
      case WeightKind::kBnVar:
        lo = 0.5f, hi = 1.5f;
        break;
      case WeightKind::kPrelu:
        lo = 0.1f, hi = 0.3f;
        break;
      default:
        break;
    }
    std::uniform_real_distribution<float> d(lo, hi);
    std::vector<float> v(static_cast<size_t>(numel(s.shape)));
    for (float& x : v)
      x = d(rng);
    store.put(s.key, s.shape, std::move(v));
  }
  return store;
}

FoldedConv fold_conv(const WeightStore& store, const std::string& conv,
                     const std::vector<int64_t>& weight_shape, bool has_bias,
                     const std::string& bn) {
  FoldedConv f;
  f.weight = store.get(conv + ".weight", weight_shape).data;
  const std::vector<int64_t> channels = {weight_shape.at(0)};
  if (has_bias) f.bias = store.get(conv + ".bias", channels).data;
  if (!bn.empty()) {
    kernels::BatchNormParams p{store.values(bn + ".weight", channels),
                               store.values(bn + ".bias", channels),
                               store.values(bn + ".running_mean", channels),
                               store.values(bn + ".running_var", channels), 1e-5f};
    kernels::fold_batchnorm(f.weight, f.bias, p, bn);
  } else if (!has_bias) {
    f.bias.assign(static_cast<size_t>(weight_shape[0]), 0.0f);
  }
  return f;
}

}  // namespace pvn3d
