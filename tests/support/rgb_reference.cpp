#include "tests/support/rgb_reference.h"

#include <cmath>
#include <random>
#include <string>

#include "kernels/adaptive_avgpool2d.h"
#include "kernels/conv2d.h"
#include "kernels/maxpool2d.h"
#include "kernels/upsample_bilinear.h"

namespace pvn3d::test {

namespace {

using kernels::Conv2dParams;

// A C x H x W activation on the host.
struct Map {
  std::vector<float> v;
  int64_t c = 0, h = 0, w = 0;
};

const std::string kPre = "cnn.model.";

Map conv(const WeightStore& ws, const std::string& key, const Map& x, int64_t out, int64_t k,
         int64_t stride, int64_t pad, bool bias) {
  const Conv2dParams p = Conv2dParams::square(x.c, out, k, stride, pad);
  const auto weight = ws.values(key + ".weight", {out, x.c, k, k});
  const auto b = bias ? ws.values(key + ".bias", {out}) : std::span<const float>{};
  return {kernels::conv2d_reference(x.v, x.h, x.w, p, weight, b), out, p.out_h(x.h), p.out_w(x.w)};
}

// When set, every BatchNorm first replaces its running statistics in `weights` by x's (perturbed).
struct Calibration {
  WeightStore* weights = nullptr;
  std::mt19937 rng;
};

void calibrate(Calibration& cal, const std::string& key, const Map& x) {
  const int64_t plane = x.h * x.w;
  std::uniform_real_distribution<double> shift(-0.2, 0.2), scale(0.7, 1.3);
  std::vector<float> mean(x.c), var(x.c);
  for (int64_t c = 0; c < x.c; ++c) {
    double s = 0, s2 = 0;
    for (int64_t i = 0; i < plane; ++i) {
      const double v = x.v[c * plane + i];
      s += v;
      s2 += v * v;
    }
    const double m = s / plane, v = std::max(s2 / plane - m * m, 1e-6);
    mean[c] = static_cast<float>(m + shift(cal.rng) * std::sqrt(v));
    var[c] = static_cast<float>(v * scale(cal.rng));
  }
  cal.weights->put(key + ".running_mean", {x.c}, mean);
  cal.weights->put(key + ".running_var", {x.c}, var);
}

// Inference-mode BatchNorm: (x - mean) / sqrt(var + eps) * gamma + beta, eps = 1e-5.
void batchnorm(const WeightStore& ws, const std::string& key, Map& x, Calibration* cal) {
  if (cal) calibrate(*cal, key, x);
  const std::vector<int64_t> shape = {x.c};
  const auto gamma = ws.values(key + ".weight", shape), beta = ws.values(key + ".bias", shape);
  const auto mean = ws.values(key + ".running_mean", shape);
  const auto var = ws.values(key + ".running_var", shape);
  const int64_t plane = x.h * x.w;
  for (int64_t c = 0; c < x.c; ++c) {
    const double inv = 1.0 / std::sqrt(static_cast<double>(var[c]) + 1e-5);
    for (int64_t i = 0; i < plane; ++i) {
      float& v = x.v[c * plane + i];
      v = static_cast<float>((v - mean[c]) * inv * gamma[c] + beta[c]);
    }
  }
}

void relu(Map& x) {
  for (float& v : x.v)
    v = std::max(v, 0.0f);
}

Map basic_block(const WeightStore& ws, const std::string& key, const Map& x, int64_t out,
                int64_t stride, bool downsample, Calibration* cal) {
  Map h = conv(ws, key + ".conv1", x, out, 3, stride, 1, false);
  batchnorm(ws, key + ".bn1", h, cal);
  relu(h);
  Map y = conv(ws, key + ".conv2", h, out, 3, 1, 1, false);
  batchnorm(ws, key + ".bn2", y, cal);
  Map shortcut = x;
  if (downsample) {
    shortcut = conv(ws, key + ".downsample.0", x, out, 1, stride, 0, false);
    batchnorm(ws, key + ".downsample.1", shortcut, cal);
  }
  for (size_t i = 0; i < y.v.size(); ++i)
    y.v[i] += shortcut.v[i];
  relu(y);
  return y;
}

RgbReference forward(const NetworkConfig& c, const WeightStore& ws, std::span<const float> image,
                     Calibration* cal) {
  Map x{std::vector<float>(image.begin(), image.end()), 3, c.height, c.width};
  x = conv(ws, kPre + "feats.conv1", x, c.resnet.stem, 7, 2, 3, false);
  batchnorm(ws, kPre + "feats.bn1", x, cal);
  relu(x);
  x = {kernels::maxpool2d_reference(x.v, x.c, x.h, x.w, kernels::Pool2dParams::square(3, 2, 1)),
       x.c, (x.h + 2 - 3) / 2 + 1, (x.w + 2 - 3) / 2 + 1};

  const int strides[4] = {1, 2, 1, 1};
  for (int l = 0; l < 4; ++l) {
    const int64_t width = c.resnet.widths[l];
    for (int i = 0; i < c.resnet.blocks[l]; ++i) {
      const int64_t stride = i == 0 ? strides[l] : 1;
      const std::string key =
          kPre + "feats.layer" + std::to_string(l + 1) + "." + std::to_string(i);
      // A projection shortcut exactly where the checkpoint has one.
      const bool downsample = ws.has(key + ".downsample.0.weight");
      x = basic_block(ws, key, x, width, stride, downsample, cal);
    }
  }

  // PSP: [stage_1, ..., stage_S, feats] along channels.
  const Map feats = x;
  std::vector<float> cat;
  for (size_t s = 0; s < c.psp.pool_sizes.size(); ++s) {
    const int64_t size = c.psp.pool_sizes[s];
    Map pooled{
        kernels::adaptive_avgpool2d_reference(feats.v, feats.c, feats.h, feats.w, size, size),
        feats.c, size, size};
    Map z =
        conv(ws, kPre + "psp.stages." + std::to_string(s) + ".1", pooled, feats.c, 1, 1, 0, false);
    const auto up = kernels::upsample_bilinear_reference(
        z.v, z.c, z.h, z.w, kernels::UpsampleParams::to_size(feats.h, feats.w, false));
    cat.insert(cat.end(), up.begin(), up.end());
  }
  cat.insert(cat.end(), feats.v.begin(), feats.v.end());
  x = {cat, feats.c * static_cast<int64_t>(c.psp.pool_sizes.size() + 1), feats.h, feats.w};
  x = conv(ws, kPre + "psp.bottleneck", x, c.psp.bottleneck, 1, 1, 0, true);
  relu(x);

  for (int k = 0; k < 3; ++k) {
    const std::string key = kPre + "up_" + std::to_string(k + 1) + ".conv.";
    Map up{kernels::upsample_bilinear_reference(x.v, x.c, x.h, x.w,
                                                kernels::UpsampleParams::by_scale(2, 2, true)),
           x.c, 2 * x.h, 2 * x.w};
    x = conv(ws, key + "1", up, c.psp.up[k], 3, 1, 1, true);
    batchnorm(ws, key + "2", x, cal);
    const float slope = ws.values(key + "3.weight", {1})[0];
    for (float& v : x.v)
      v = v > 0 ? v : slope * v;
  }

  RgbReference r;
  r.features = x.v;
  r.embedding = conv(ws, kPre + "final.0", x, c.psp.embedding, 1, 1, 0, true).v;
  return r;
}

}  // namespace

RgbReference rgb_branch_reference(const NetworkConfig& config, const WeightStore& weights,
                                  std::span<const float> image) {
  return forward(config, weights, image, nullptr);
}

WeightStore calibrate_rgb_batchnorm(const NetworkConfig& config, const WeightStore& weights,
                                    std::span<const float> image, uint32_t seed) {
  WeightStore calibrated = weights;
  Calibration cal{&calibrated, std::mt19937(seed)};
  forward(config, calibrated, image, &cal);
  return calibrated;
}

}  // namespace pvn3d::test
