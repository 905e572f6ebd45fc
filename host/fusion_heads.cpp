#include "host/fusion_heads.h"

#include <vector>

#include "host/shared_mlp.h"
#include "kernels/broadcast_points.h"
#include "kernels/gemm.h"
#include "kernels/mean_points.h"

namespace pvn3d {

namespace {

TensorId rows_of(Graph& g, const std::string& name, TensorId base, int64_t row0, int64_t rows,
                 int64_t n) {
  return g.view(name, base, row0 * n, TensorDesc{Shape{rows, n}, g.desc(base).dtype});
}

// Columns [c0, c0 + cols) of a row-major [rows, width] matrix.
std::vector<float> columns(const std::vector<float>& w, int64_t rows, int64_t width, int64_t c0,
                           int64_t cols) {
  std::vector<float> out(static_cast<size_t>(rows * cols));
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c)
      out[r * cols + c] = w[r * width + c0 + c];
  return out;
}

// A head's first layer (or the three heads' first layers stacked, `out` rows of W [out, in]):
// over the fused tensor (kBroadcast), or over the per-point rows with the global part folded into
// a device-side bias.
TensorId add_first_layer(Graph& g, const FusionOutput& fusion, const std::string& name,
                         const FoldedConv& f, int64_t out, int64_t in) {
  if (fusion.mode == GlobalFeature::kBroadcast)
    return add_conv1x1(g, name, fusion.fused, f.weight, f.bias, out, in, true);
  // W [per_point | global]: the global part plus the bias is one GEMM over one column,
  // computed into Mpad rows (zero rows beyond `out`) so its output is the packed bias.
  const int64_t pp = g.desc(fusion.per_point).shape[0];
  const int64_t gl = in - pp;
  const int64_t mpad = kernels::gemm_padded_rows(out);
  std::vector<float> wg = columns(f.weight, out, in, pp, gl);
  wg.resize(static_cast<size_t>(mpad * gl), 0.0f);
  std::vector<float> bias = f.bias;
  bias.resize(static_cast<size_t>(mpad), 0.0f);
  const TensorId gbias =
      kernels::add_gemm(g, name + ".global", fusion.global, wg, bias, mpad, gl, {.relu = false});
  const TensorId packed =
      g.view(name + ".global_bias", gbias, 0, TensorDesc{Shape{mpad}, g.desc(gbias).dtype});
  return add_conv1x1_device_bias(g, name, fusion.per_point, columns(f.weight, out, in, 0, pp), out,
                                 pp, packed, true);
}

struct HeadSpec {
  std::string name;  // the official module: SEG_layer, KpOF_layer, CtrOf_layer
  std::vector<int> hidden;
  int64_t out_channels;
};

// `name`.0.conv (no bias) + normlayer.bn, folded.
FoldedConv first_layer_weights(const WeightStore& weights, const HeadSpec& h, int64_t in) {
  return fold_conv(weights, h.name + ".0.conv", {h.hidden[0], in, 1}, false,
                   h.name + ".0.normlayer.bn");
}

// Layers 1.. of a head from its first layer's output x: `name`.{1,2}.conv (no bias) + BN + ReLU,
// then `name`.3.conv with bias.
TensorId add_head_rest(Graph& g, const WeightStore& weights, const HeadSpec& h, TensorId x) {
  int64_t in = h.hidden[0];
  for (size_t l = 1; l <= h.hidden.size(); ++l) {
    const std::string p = h.name + "." + std::to_string(l);
    const bool last = l == h.hidden.size();
    const int64_t out = last ? h.out_channels : h.hidden[l];
    const FoldedConv f = fold_conv(weights, p + ".conv", {out, in, 1}, last,
                                   last ? std::string() : p + ".normlayer.bn");
    x = add_conv1x1(g, p, x, f.weight, f.bias, out, in, !last);
    in = out;
  }
  return x;
}

// Vulkan's largest allowed minStorageBufferOffsetAlignment / minTexelBufferOffsetAlignment: a
// view at a multiple of this binds on every device.
constexpr int64_t kAnyDeviceOffsetAlignment = 256;
// Vulkan's smallest allowed maxStorageBufferRange: one binding of this many bytes works anywhere.
constexpr int64_t kAnyDeviceStorageRange = int64_t{1} << 27;

}  // namespace

FusionInput declare_fusion_input(Graph& g, const NetworkConfig& config, GlobalFeature mode,
                                 DType features) {
  const int64_t n = config.num_points;
  const int64_t rgb = config.rgb_feature_channels(), pt = config.point_feature_channels();
  const int64_t per_point = rgb + pt + 2 * int64_t{config.fusion.conv2};
  const int64_t rows = mode == GlobalFeature::kBroadcast ? config.fused_channels() : per_point;
  FusionInput in;
  in.mode = mode;
  in.fused = g.tensor("rgbd_feat.fused", TensorDesc{Shape{rows, n}, features});
  in.rgb_emb = rows_of(g, "rgbd_feat.rgb_emb", in.fused, 0, rgb, n);
  in.point_emb = rows_of(g, "rgbd_feat.cld_emb", in.fused, rgb, pt, n);
  return in;
}

FusionOutput add_dense_fusion(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                              const FusionInput& input) {
  const int64_t n = config.num_points;
  const int64_t rgb = config.rgb_feature_channels(), pt = config.point_feature_channels();
  const int64_t c2 = config.fusion.conv2, c3 = config.fusion.conv3, c4 = config.fusion.conv4;
  const int64_t feat1 = rgb + pt;
  auto conv = [&](const std::string& key, int64_t out, int64_t in) {
    return fold_conv(weights, "rgbd_feat." + key, {out, in, 1}, true, "");
  };

  FusionOutput out;
  out.mode = input.mode;
  const FoldedConv c2_rgb = conv("conv2_rgb", c2, rgb);
  add_conv1x1(g, "rgbd_feat.conv2_rgb", input.rgb_emb, c2_rgb.weight, c2_rgb.bias, c2, rgb, true,
              rows_of(g, "rgbd_feat.feat_2_rgb", input.fused, feat1, c2, n));
  const FoldedConv c2_cld = conv("conv2_cld", c2, pt);
  add_conv1x1(g, "rgbd_feat.conv2_cld", input.point_emb, c2_cld.weight, c2_cld.bias, c2, pt, true,
              rows_of(g, "rgbd_feat.feat_2_cld", input.fused, feat1 + c2, c2, n));
  const FoldedConv c3w = conv("conv3", c3, feat1);
  const TensorId f1 = rows_of(g, "rgbd_feat.feat_1", input.fused, 0, feat1, n);
  const TensorId x3 = add_conv1x1(g, "rgbd_feat.conv3", f1, c3w.weight, c3w.bias, c3, feat1, true);
  const FoldedConv c4w = conv("conv4", c4, c3);
  const TensorId x4 = add_conv1x1(g, "rgbd_feat.conv4", x3, c4w.weight, c4w.bias, c4, c3, true);
  out.global = kernels::add_mean_points(g, "rgbd_feat.ap1", x4);
  out.per_point = rows_of(g, "rgbd_feat.per_point", input.fused, 0, feat1 + 2 * c2, n);
  if (input.mode == GlobalFeature::kBroadcast) {
    kernels::add_broadcast_points(
        g, "rgbd_feat.repeat", out.global, n,
        rows_of(g, "rgbd_feat.global", input.fused, feat1 + 2 * c2, c4, n));
    out.fused = input.fused;
  }
  return out;
}

// The three heads' first layers read the same input. Stacked into one GEMM they read it once
// instead of once per head, and each head goes on from its rows of the output: the same products
// and sums per output, so the same values. Heads are stacked in order while the stack's output
// fits one storage binding on every device (Vulkan guarantees maxStorageBufferRange >= 2^27
// bytes: the full network's three 1024 x 12288 layers are 144 MiB together, so there SEG_layer
// and KpOF_layer share a GEMM and CtrOf_layer has its own) and each head's rows start at an
// offset every device can bind.
Heads add_heads(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                const FusionOutput& fusion) {
  const HeadSpec specs[3] = {{"SEG_layer", config.heads.seg, config.num_classes},
                             {"KpOF_layer", config.heads.kp, int64_t{3} * config.num_keypoints},
                             {"CtrOf_layer", config.heads.ctr, 3}};
  const int64_t in = config.fused_channels(), n = config.num_points;
  const TensorId input = fusion.mode == GlobalFeature::kBroadcast ? fusion.fused : fusion.per_point;
  const int64_t row_bytes = n * static_cast<int64_t>(dtype_size(g.desc(input).dtype));
  TensorId first[3];
  for (size_t begin = 0; begin < 3;) {
    // The stack [begin, end): grown while it fits.
    size_t end = begin + 1;
    int64_t rows = specs[begin].hidden[0];
    while (end < 3 && (rows * row_bytes) % kAnyDeviceOffsetAlignment == 0 &&
           (rows + specs[end].hidden[0]) * row_bytes <= kAnyDeviceStorageRange)
      rows += specs[end++].hidden[0];
    if (end == begin + 1) {
      first[begin] = add_first_layer(g, fusion, specs[begin].name + ".0",
                                     first_layer_weights(weights, specs[begin], in),
                                     specs[begin].hidden[0], in);
    } else {
      FoldedConv stacked;
      std::string name = "heads";
      for (size_t i = begin; i < end; ++i) {
        const FoldedConv f = first_layer_weights(weights, specs[i], in);
        stacked.weight.insert(stacked.weight.end(), f.weight.begin(), f.weight.end());
        stacked.bias.insert(stacked.bias.end(), f.bias.begin(), f.bias.end());
        name += "." + specs[i].name;
      }
      const TensorId x = add_first_layer(g, fusion, name + ".0", stacked, rows, in);
      int64_t row0 = 0;
      for (size_t i = begin; i < end; ++i) {
        first[i] = rows_of(g, specs[i].name + ".0", x, row0, specs[i].hidden[0], n);
        row0 += specs[i].hidden[0];
      }
    }
    begin = end;
  }
  Heads h;
  h.seg = add_head_rest(g, weights, specs[0], first[0]);
  h.kp = add_head_rest(g, weights, specs[1], first[1]);
  h.ctr = add_head_rest(g, weights, specs[2], first[2]);
  return h;
}

}  // namespace pvn3d
