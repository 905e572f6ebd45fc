#include "kernels/upsample_bilinear.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "kernels/image_grid.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;

// PyTorch's area_pixel_compute_source_index, in float like its CPU and CUDA kernels.
float source_index(float r, int64_t dst, bool align_corners) {
  if (align_corners) return r * static_cast<float>(dst);
  return std::max(r * (static_cast<float>(dst) + 0.5f) - 0.5f, 0.0f);
}

}  // namespace

UpsampleParams UpsampleParams::to_size(int64_t h, int64_t w, bool align_corners) {
  UpsampleParams p;
  p.out_h = h;
  p.out_w = w;
  p.align_corners = align_corners;
  return p;
}

UpsampleParams UpsampleParams::by_scale(double scale_h, double scale_w, bool align_corners) {
  UpsampleParams p;
  p.scale_h = scale_h;
  p.scale_w = scale_w;
  p.align_corners = align_corners;
  return p;
}

void UpsampleParams::validate() const {
  if (has_scale()) return;
  if (scale_h != 0 || scale_w != 0)
    throw std::invalid_argument("bilinear upsampling: scale factors " + std::to_string(scale_h) +
                                " x " + std::to_string(scale_w) + " must both be positive");
  if (out_h <= 0 || out_w <= 0)
    throw std::invalid_argument("bilinear upsampling: output size " + std::to_string(out_h) +
                                " x " + std::to_string(out_w) + " must be positive");
}

int64_t UpsampleParams::output_h(int64_t in_h) const {
  return has_scale() ? static_cast<int64_t>(std::floor(static_cast<double>(in_h) * scale_h))
                     : out_h;
}

int64_t UpsampleParams::output_w(int64_t in_w) const {
  return has_scale() ? static_cast<int64_t>(std::floor(static_cast<double>(in_w) * scale_w))
                     : out_w;
}

std::string UpsampleParams::str() const {
  std::string s = has_scale() ? "x" + std::to_string(scale_h) + "x" + std::to_string(scale_w)
                              : "to " + std::to_string(out_h) + "x" + std::to_string(out_w);
  return align_corners ? s + " align_corners" : s;
}

float upsample_coordinate_scale(int64_t in, int64_t out, bool align_corners, double scale) {
  if (align_corners)
    return out > 1 ? static_cast<float>(in - 1) / static_cast<float>(out - 1) : 0.0f;
  if (scale > 0) return static_cast<float>(1.0 / scale);
  return static_cast<float>(in) / static_cast<float>(out);
}

UpsampleBilinearOp::UpsampleBilinearOp(UpsampleParams params) : p_(params) {
  p_.validate();
}

std::vector<TensorDesc> UpsampleBilinearOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  const TensorDesc& x = in[0];
  if (!is_float(x.dtype) || x.shape.rank() != 3 || x.shape[1] <= 0 || x.shape[2] <= 0)
    throw std::invalid_argument("input x must be f32 or f16 [C, H, W] with H, W >= 1, got " +
                                x.str());
  const int64_t ho = p_.output_h(x.shape[1]), wo = p_.output_w(x.shape[2]);
  if (ho <= 0 || wo <= 0)
    throw std::invalid_argument("upsampling " + x.shape.str() + " " + p_.str() +
                                " gives an empty output");
  checked_i32(x.shape.numel(), "input elements");
  checked_i32(x.shape[0] * ho * wo, "output elements");
  return {TensorDesc{Shape{x.shape[0], ho, wo}, x.dtype}};
}

void UpsampleBilinearOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                                const std::vector<BoundTensor>& out) const {
  const Shape& xs = in[0].desc.shape;
  const Shape& ys = out[0].desc.shape;
  struct Push {
    int32_t h, w, ho, wo;
    float rh, rw;
    PVN3D_PUSH_FIELDS(Push, h, w, ho, wo, rh, rw)
  } push{checked_i32(xs[1], "H"),
         checked_i32(xs[2], "W"),
         checked_i32(ys[1], "Ho"),
         checked_i32(ys[2], "Wo"),
         upsample_coordinate_scale(xs[1], ys[1], p_.align_corners, p_.scale_h),
         upsample_coordinate_scale(xs[2], ys[2], p_.align_corners, p_.scale_w)};
  const Pipeline& pipe =
      rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::upsample_bilinear,
                                  shaders::upsample_bilinear_fp16, "upsample_bilinear"),
                   SpecConstants().set(0, kLocal).set_bool(1, p_.align_corners));
  const VkFormat x_format = feature_texel_format(in[0].desc.dtype, 1);
  if (!rec.texel_buffer_fits(x_format, static_cast<uint64_t>(xs.numel())))
    throw std::invalid_argument("input " + xs.str() + " is too large for a texel buffer here");
  const Binding bindings[] = {Binding::texel_read(in[0], x_format), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, image_grid(ys, kLocal, rec.device().limits));
}

TensorId add_upsample_bilinear(Graph& g, const std::string& name, TensorId x,
                               const UpsampleParams& params, TensorId into) {
  std::vector<TensorId> into_list;
  if (into.valid()) into_list.push_back(into);
  return g.add1(name, std::make_shared<UpsampleBilinearOp>(params), {x}, into_list);
}

std::vector<float> upsample_bilinear_reference(std::span<const float> x, int64_t c, int64_t h,
                                               int64_t w, const UpsampleParams& p) {
  const int64_t ho = p.output_h(h), wo = p.output_w(w);
  const float rh = upsample_coordinate_scale(h, ho, p.align_corners, p.scale_h);
  const float rw = upsample_coordinate_scale(w, wo, p.align_corners, p.scale_w);
  std::vector<float> out(static_cast<size_t>(c * ho * wo));
  for (int64_t oy = 0; oy < ho; ++oy) {
    const float sy = source_index(rh, oy, p.align_corners);
    const int64_t y0 = static_cast<int64_t>(sy);
    const int64_t y1 = y0 < h - 1 ? y0 + 1 : y0;
    const double ly = sy - static_cast<float>(y0);
    for (int64_t ox = 0; ox < wo; ++ox) {
      const float sx = source_index(rw, ox, p.align_corners);
      const int64_t x0 = static_cast<int64_t>(sx);
      const int64_t x1 = x0 < w - 1 ? x0 + 1 : x0;
      const double lx = sx - static_cast<float>(x0);
      for (int64_t ch = 0; ch < c; ++ch) {
        const float* pl = x.data() + ch * h * w;
        const double top = (1 - lx) * pl[y0 * w + x0] + lx * pl[y0 * w + x1];
        const double bottom = (1 - lx) * pl[y1 * w + x0] + lx * pl[y1 * w + x1];
        out[(ch * ho + oy) * wo + ox] = static_cast<float>((1 - ly) * top + ly * bottom);
      }
    }
  }
  return out;
}

}  // namespace pvn3d::kernels
