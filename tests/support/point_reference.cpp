#include "tests/support/point_reference.h"

#include <algorithm>
#include <cmath>

#include "kernels/ball_query.h"
#include "kernels/furthest_point_sample.h"
#include "kernels/gemm.h"
#include "kernels/group_points.h"
#include "kernels/mean_points.h"
#include "kernels/reduce_max_groups.h"
#include "kernels/three_interpolate.h"
#include "kernels/three_nn.h"

namespace pvn3d::test {

namespace {

using Vec = std::vector<float>;

// Conv (no bias) + BatchNorm (inference: (y - mean) / sqrt(var + 1e-5) * gamma + beta) + ReLU
// over x [in, cols].
Vec conv_bn_relu(const WeightStore& w, const std::string& conv, const std::string& bn,
                 std::vector<int64_t> shape, const Vec& x, int64_t cols) {
  const int64_t out = shape[0], in = shape[1];
  Vec y = kernels::gemm_reference(x, in, cols, w.values(conv + ".weight", shape), {}, out, false);
  const std::vector<int64_t> c = {out};
  const auto gamma = w.values(bn + ".weight", c), beta = w.values(bn + ".bias", c);
  const auto mean = w.values(bn + ".running_mean", c), var = w.values(bn + ".running_var", c);
  for (int64_t o = 0; o < out; ++o) {
    const double scale = gamma[o] / std::sqrt(static_cast<double>(var[o]) + 1e-5);
    for (int64_t j = 0; j < cols; ++j) {
      const double v = (y[o * cols + j] - static_cast<double>(mean[o])) * scale + beta[o];
      y[o * cols + j] = static_cast<float>(std::max(v, 0.0));
    }
  }
  return y;
}

// Conv with bias, optional ReLU, no BatchNorm.
Vec conv_bias(const WeightStore& w, const std::string& conv, std::vector<int64_t> shape,
              const Vec& x, int64_t cols, bool relu) {
  return kernels::gemm_reference(x, shape[1], cols, w.values(conv + ".weight", shape),
                                 w.values(conv + ".bias", {shape[0]}), shape[0], relu);
}

Vec shared_mlp(const WeightStore& w, const std::string& prefix, Vec x, int64_t in,
               const std::vector<int>& widths, int64_t cols, bool conv2d) {
  for (size_t l = 0; l < widths.size(); ++l) {
    const std::string p = prefix + ".layer" + std::to_string(l);
    std::vector<int64_t> shape = {widths[l], in, 1};
    if (conv2d) shape.push_back(1);
    x = conv_bn_relu(w, p + ".conv", p + ".normlayer.bn", shape, x, cols);
    in = widths[l];
  }
  return x;
}

void append(Vec& a, const Vec& b) {
  a.insert(a.end(), b.begin(), b.end());
}

Vec head(const WeightStore& w, const std::string& name, const Vec& x, int64_t in,
         const std::vector<int>& hidden, int64_t out, int64_t n) {
  Vec y = x;
  for (size_t l = 0; l < hidden.size(); ++l) {
    const std::string p = name + "." + std::to_string(l);
    y = conv_bn_relu(w, p + ".conv", p + ".normlayer.bn", {hidden[l], in, 1}, y, n);
    in = hidden[l];
  }
  return conv_bias(w, name + "." + std::to_string(hidden.size()) + ".conv", {out, in, 1}, y, n,
                   false);
}

}  // namespace

PointNetworkReference point_network_reference(const NetworkConfig& config,
                                              const WeightStore& weights, const Vec& cloud,
                                              const Vec& rgb_emb) {
  const PointNetConfig& pn = config.pointnet;
  const int64_t n = config.num_points;
  PointNetworkReference r;

  // l_xyz[0], l_features[0]: the cloud split into xyz and features.
  std::vector<Vec> l_xyz = {Vec(cloud.begin(), cloud.begin() + 3 * n)};
  std::vector<Vec> l_features = {Vec(cloud.begin() + 3 * n, cloud.end())};
  std::vector<int64_t> l_points = {n}, l_channels = {pn.input_features};

  for (size_t i = 0; i < pn.sa.size(); ++i) {
    const SaConfig& sa = pn.sa[i];
    const int64_t prev = l_points.back(), channels = l_channels.back();
    const auto fps = kernels::furthest_point_sample_reference(l_xyz.back(), prev, sa.npoint);
    r.fps_idx.push_back(fps.idx);
    Vec level;
    for (size_t s = 0; s < sa.scales.size(); ++s) {
      const SaScaleConfig& sc = sa.scales[s];
      const kernels::BallQueryScale one[] = {{sc.radius, sc.nsample}};
      const auto idx =
          kernels::ball_query_reference(l_xyz.back(), prev, fps.centres, sa.npoint, one);
      const Vec grouped =
          kernels::group_points_reference(l_xyz.back(), l_features.back(), channels, prev,
                                          fps.centres, sa.npoint, idx, sc.nsample, 0, sc.nsample);
      const Vec mlp = shared_mlp(
          weights, "pointnet2.SA_modules." + std::to_string(i) + ".mlps." + std::to_string(s),
          grouped, 3 + channels, sc.mlp, sa.npoint * sc.nsample, true);
      append(level,
             kernels::reduce_max_groups_reference(mlp, sc.mlp.back() * sa.npoint, sc.nsample));
    }
    l_xyz.push_back(fps.centres);
    l_features.push_back(level);
    l_points.push_back(sa.npoint);
    l_channels.push_back(sa.out_channels());
  }

  // FP_modules[i] for i = 3, 2, 1, 0: l_features[i] = FP(l_xyz[i], l_xyz[i+1], l_features[i],
  // l_features[i+1]).
  for (size_t step = 0; step < pn.fp.size(); ++step) {
    const size_t i = pn.fp.size() - 1 - step;
    const int64_t unknown = l_points[i], known = l_points[i + 1];
    const auto nn = kernels::three_nn_reference(l_xyz[i], unknown, l_xyz[i + 1], known);
    Vec cat = kernels::three_interpolate_reference(l_features[i + 1], l_channels[i + 1], known,
                                                   nn.idx, nn.weight, unknown);
    append(cat, l_features[i]);
    l_features[i] = shared_mlp(weights, "pointnet2.FP_modules." + std::to_string(i) + ".mlp", cat,
                               l_channels[i + 1] + l_channels[i], pn.fp[i], unknown, true);
    l_channels[i] = pn.fp[i].back();
  }
  r.point_features = l_features[0];

  // DenseFusion.
  const int64_t rgb = config.rgb_feature_channels(), pt = config.point_feature_channels();
  const int64_t c2 = config.fusion.conv2, c3 = config.fusion.conv3, c4 = config.fusion.conv4;
  Vec feat1 = rgb_emb;
  append(feat1, r.point_features);
  Vec feat2 = conv_bias(weights, "rgbd_feat.conv2_rgb", {c2, rgb, 1}, rgb_emb, n, true);
  append(feat2, conv_bias(weights, "rgbd_feat.conv2_cld", {c2, pt, 1}, r.point_features, n, true));
  const Vec x3 = conv_bias(weights, "rgbd_feat.conv3", {c3, rgb + pt, 1}, feat1, n, true);
  const Vec x4 = conv_bias(weights, "rgbd_feat.conv4", {c4, c3, 1}, x3, n, true);
  const Vec global = kernels::mean_points_reference(x4, c4, n);
  r.fused = feat1;
  append(r.fused, feat2);
  for (int64_t c = 0; c < c4; ++c)
    r.fused.insert(r.fused.end(), static_cast<size_t>(n), global[c]);

  const int64_t fused = config.fused_channels();
  r.seg = head(weights, "SEG_layer", r.fused, fused, config.heads.seg, config.num_classes, n);
  r.kp = head(weights, "KpOF_layer", r.fused, fused, config.heads.kp, 3 * config.num_keypoints, n);
  r.ctr = head(weights, "CtrOf_layer", r.fused, fused, config.heads.ctr, 3, n);
  return r;
}

}  // namespace pvn3d::test
