// Bilinear resampling of a C x H x W image, PyTorch's F.interpolate(mode='bilinear') with both
// corner conventions, to a size or by a scale factor (torch 1.x, recompute_scale_factor unset):
//
//   align_corners = true:  src = dst * (in - 1) / (out - 1)         (0 when out == 1)
//   align_corners = false: src = max((dst + 0.5) * r - 0.5, 0),  r = 1 / scale when a scale
//                          factor is given, in / out otherwise
//   i0 = floor(src), i1 = min(i0 + 1, in - 1), out = lerp(x[i0], x[i1], src - i0) per axis.
//
// With a scale factor the output size is floor(in * scale). The RGB branch uses both conventions:
// the PSP stages resize to the feature map with align_corners = false, the decoder's
// nn.Upsample(scale_factor=2, align_corners=True) doubles the size (only the sizes matter then).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

struct UpsampleParams {
  int64_t out_h = 0, out_w = 0;     // a size (used when the scales are 0)
  double scale_h = 0, scale_w = 0;  // or scale factors (> 0)
  bool align_corners = false;

  static UpsampleParams to_size(int64_t h, int64_t w, bool align_corners);
  static UpsampleParams by_scale(double scale_h, double scale_w, bool align_corners);
  bool has_scale() const { return scale_h > 0 && scale_w > 0; }
  // Throws std::invalid_argument when neither a positive size nor positive scales are given.
  void validate() const;
  int64_t output_h(int64_t in_h) const;
  int64_t output_w(int64_t in_w) const;
  std::string str() const;  // "to 60x80" / "x2x2 align_corners"
};

// PyTorch's area_pixel_compute_scale: the factor r that maps output to input coordinates along
// one axis. `scale` is the scale factor or 0.
float upsample_coordinate_scale(int64_t in, int64_t out, bool align_corners, double scale);

class UpsampleBilinearOp : public Op {
 public:
  explicit UpsampleBilinearOp(UpsampleParams params);
  std::string type() const override { return "upsample_bilinear"; }
  // Input: x [C, H, W]. Output: [C, Ho, Wo].
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  UpsampleParams p_;
};

// `into`, when valid, is a declared tensor or view that the op writes (a concatenation slice).
TensorId add_upsample_bilinear(Graph& g, const std::string& name, TensorId x,
                               const UpsampleParams& params, TensorId into = {});

// CPU reference: x is [c, h, w].
std::vector<float> upsample_bilinear_reference(std::span<const float> x, int64_t c, int64_t h,
                                               int64_t w, const UpsampleParams& p);

}  // namespace pvn3d::kernels
