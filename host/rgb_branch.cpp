#include "host/rgb_branch.h"

#include "kernels/adaptive_avgpool2d.h"
#include "kernels/gather_points.h"
#include "kernels/maxpool2d.h"
#include "kernels/upsample_bilinear.h"
#include "runtime/error.h"

namespace pvn3d {

namespace {

using kernels::Activation;
using kernels::Conv2dParams;

const std::string kKeys = "cnn.model.";  // official state_dict prefix
const std::string kNodes = "cnn.";       // our node names: the keys without "model."

// Builds the convolutions of one branch, reading and folding their weights.
class Builder {
 public:
  Builder(Graph& g, const NetworkConfig& c, const WeightStore& w, const RgbBranchOptions& o)
      : g_(g), c_(c), w_(w), o_(o) {}

  // A convolution whose weight is `key.weight` [out, in, k, k], with `key.bias` when `bias`, and
  // the BatchNorm `bn` (empty: none) folded in.
  TensorId conv(const std::string& node, const std::string& key, TensorId x, Conv2dParams p,
                bool bias, const std::string& bn, TensorId residual = {}, TensorId into = {},
                std::vector<float> slope = {}) {
    const FoldedConv f =
        fold_conv(w_, key, {p.out_channels, p.in_channels, p.kernel_h, p.kernel_w}, bias, bn);
    TensorId y =
        kernels::add_conv2d(g_, node, x, p, {f.weight, f.bias, slope}, residual, into, o_.conv);
    if (o_.layers) {
      const TensorDesc& d = g_.desc(y);
      o_.layers->push_back(
          {node, p, d.shape[1], d.shape[2], kernels::choose_conv_algorithm(p, o_.conv)});
    }
    return y;
  }

  // torchvision's BasicBlock: relu(bn2(conv2(relu(bn1(conv1(x))))) + shortcut(x)).
  TensorId basic_block(const std::string& name, TensorId x, int64_t in, int64_t out, int64_t stride,
                       bool downsample, TensorId into) {
    const std::string key = kKeys + name + ".";
    const std::string node = kNodes + name + ".";
    Conv2dParams p1 = Conv2dParams::square(in, out, 3, stride, 1);
    p1.activation = Activation::kRelu;
    TensorId h = conv(node + "conv1", key + "conv1", x, p1, false, key + "bn1");
    TensorId shortcut = x;
    if (downsample)
      shortcut = conv(node + "downsample", key + "downsample.0", x,
                      Conv2dParams::square(in, out, 1, stride, 0), false, key + "downsample.1");
    Conv2dParams p2 = Conv2dParams::square(out, out, 3, 1, 1);
    p2.activation = Activation::kRelu;
    p2.residual = true;
    return conv(node + "conv2", key + "conv2", h, p2, false, key + "bn2", shortcut, into);
  }

  TensorId features(TensorId image) {
    const TensorDesc& d = g_.desc(image);
    if (!is_float(d.dtype) || d.shape != Shape{3, c_.height, c_.width})
      throw GraphError("the RGB branch of configuration '" + c_.name +
                       "' takes an image f32 or f16 [3, " + std::to_string(c_.height) + ", " +
                       std::to_string(c_.width) + "], got " + d.str());
    // Every feature of the branch keeps the image's dtype (kernels/precision.h).
    const DType ft = d.dtype;
    const auto& r = c_.resnet;
    Conv2dParams stem = Conv2dParams::square(3, r.stem, 7, 2, 3);
    stem.activation = Activation::kRelu;
    TensorId x = conv(kNodes + "feats.conv1", kKeys + "feats.conv1", image, stem, false,
                      kKeys + "feats.bn1");
    x = kernels::add_maxpool2d(g_, kNodes + "feats.maxpool", x,
                               kernels::Pool2dParams::square(3, 2, 1));

    // layer4's last block writes straight into the last slice of the PSP concatenation.
    const int64_t fh = c_.height / 8, fw = c_.width / 8, feats = r.widths[3];
    const int64_t stages = static_cast<int64_t>(c_.psp.pool_sizes.size());
    const int64_t slice = feats * fh * fw;
    TensorId cat =
        g_.tensor(kNodes + "psp.cat", TensorDesc{Shape{feats * (stages + 1), fh, fw}, ft});
    TensorId feats_view = g_.view(kNodes + "psp.cat.feats", cat, stages * slice,
                                  TensorDesc{Shape{feats, fh, fw}, ft});

    const int strides[4] = {1, 2, 1, 1};
    int64_t in = r.stem;
    for (int l = 0; l < 4; ++l) {
      for (int i = 0; i < r.blocks[l]; ++i) {
        const int64_t block_in = i == 0 ? in : r.widths[l];
        const int64_t stride = i == 0 ? strides[l] : 1;
        // The same rule as expected_weights(): a projection shortcut where the shape changes.
        const bool downsample = i == 0 && (stride != 1 || block_in != r.widths[l]);
        const bool last = l == 3 && i == r.blocks[l] - 1;
        x = basic_block("feats.layer" + std::to_string(l + 1) + "." + std::to_string(i), x,
                        block_in, r.widths[l], stride, downsample, last ? feats_view : TensorId{});
      }
      in = r.widths[l];
    }

    // PSP: pool -> 1x1 conv (no bias, no BN, no activation) -> bilinear back to fh x fw
    // (align_corners = false), each into its slice; then the bottleneck over the concatenation.
    for (int64_t s = 0; s < stages; ++s) {
      const std::string node = kNodes + "psp.stages." + std::to_string(s);
      const int64_t size = c_.psp.pool_sizes[s];
      TensorId pooled = kernels::add_adaptive_avgpool2d(g_, node + ".pool", feats_view, size, size);
      TensorId z = conv(node + ".conv", kKeys + "psp.stages." + std::to_string(s) + ".1", pooled,
                        Conv2dParams::square(feats, feats, 1), false, "");
      kernels::add_upsample_bilinear(
          g_, node + ".up", z, kernels::UpsampleParams::to_size(fh, fw, false),
          g_.view(node + ".slice", cat, s * slice, TensorDesc{Shape{feats, fh, fw}, ft}));
    }
    Conv2dParams bottleneck = Conv2dParams::square(feats * (stages + 1), c_.psp.bottleneck, 1);
    bottleneck.activation = Activation::kRelu;
    x = conv(kNodes + "psp.bottleneck", kKeys + "psp.bottleneck", cat, bottleneck, true, "");

    // up_k: nn.Upsample(scale_factor=2, bilinear, align_corners=True) -> 3x3 conv + bias -> BN ->
    // PReLU (one shared slope).
    in = c_.psp.bottleneck;
    for (int k = 0; k < 3; ++k) {
      const std::string name = "up_" + std::to_string(k + 1);
      const std::string key = kKeys + name + ".conv.";
      x = kernels::add_upsample_bilinear(g_, kNodes + name + ".upsample", x,
                                         kernels::UpsampleParams::by_scale(2, 2, true));
      Conv2dParams p = Conv2dParams::square(in, c_.psp.up[k], 3, 1, 1);
      p.activation = Activation::kPrelu;
      const auto slope = w_.values(key + "3.weight", {1});
      x = conv(kNodes + name + ".conv", key + "1", x, p, true, key + "2", {}, {},
               std::vector<float>(slope.begin(), slope.end()));
      in = c_.psp.up[k];
    }
    return x;
  }

  TensorId final_layer(TensorId features, TensorId into = {}) {
    const int64_t in = c_.psp.up[2], out = c_.psp.embedding;
    const FoldedConv f = fold_conv(w_, kKeys + "final.0", {out, in, 1, 1}, true, "");
    // A copy: the graph's tensors may move as the GEMM adds its own.
    const TensorDesc d = g_.desc(features);
    if (d.shape.rank() < 2 || d.shape[0] != in)
      throw GraphError("`final` takes features [" + std::to_string(in) + ", ...], got " + d.str());
    TensorId y = kernels::add_gemm(g_, kNodes + "final", features, f.weight, f.bias, out, in,
                                   {.variant = o_.conv.gemm}, into);
    if (o_.layers && d.shape.rank() == 3)
      o_.layers->push_back({kNodes + "final", Conv2dParams::square(in, out, 1), d.shape[1],
                            d.shape[2], kernels::ConvAlgorithm::kGemm});
    return y;
  }

 private:
  Graph& g_;
  const NetworkConfig& c_;
  const WeightStore& w_;
  const RgbBranchOptions& o_;
};

}  // namespace

TensorId build_rgb_features(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                            TensorId image, const RgbBranchOptions& options) {
  return Builder(g, config, weights, options).features(image);
}

TensorId add_rgb_final(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                       TensorId features, const RgbBranchOptions& options) {
  return Builder(g, config, weights, options).final_layer(features);
}

TensorId build_rgb_branch(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                          TensorId image, const RgbBranchOptions& options) {
  Builder b(g, config, weights, options);
  return b.final_layer(b.features(image));
}

TensorId build_rgb_branch_at_points(Graph& g, const NetworkConfig& config,
                                    const WeightStore& weights, TensorId image, TensorId choose,
                                    const RgbBranchOptions& options, TensorId into) {
  Builder b(g, config, weights, options);
  TensorId features = b.features(image);
  TensorId at_points = kernels::add_gather_points(g, kNodes + "choose", features, choose);
  return b.final_layer(at_points, into);
}

}  // namespace pvn3d
