#include "kernels/maxpool2d.h"

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "kernels/image_grid.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;

}  // namespace

Pool2dParams Pool2dParams::square(int64_t kernel, int64_t stride, int64_t pad, int64_t dilation) {
  return {kernel, kernel, stride, stride, pad, pad, dilation, dilation};
}

int64_t Pool2dParams::out_h(int64_t h) const {
  return (h + 2 * pad_h - dilation_h * (kernel_h - 1) - 1) / stride_h + 1;
}

int64_t Pool2dParams::out_w(int64_t w) const {
  return (w + 2 * pad_w - dilation_w * (kernel_w - 1) - 1) / stride_w + 1;
}

void Pool2dParams::validate() const {
  if (kernel_h <= 0 || kernel_w <= 0 || stride_h <= 0 || stride_w <= 0 || dilation_h <= 0 ||
      dilation_w <= 0)
    throw std::invalid_argument("max pool " + str() +
                                ": kernel, stride and dilation must be positive");
  if (pad_h < 0 || pad_w < 0 || pad_h > kernel_h / 2 || pad_w > kernel_w / 2)
    throw std::invalid_argument("max pool " + str() +
                                ": padding must be between 0 and half the kernel size");
}

std::string Pool2dParams::str() const {
  auto t = [](int64_t a, int64_t b) { return std::to_string(a) + "x" + std::to_string(b); };
  return "k" + t(kernel_h, kernel_w) + " s" + t(stride_h, stride_w) + " p" + t(pad_h, pad_w) +
         " d" + t(dilation_h, dilation_w);
}

MaxPool2dOp::MaxPool2dOp(Pool2dParams params) : p_(params) {
  p_.validate();
}

std::vector<TensorDesc> MaxPool2dOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  const TensorDesc& x = in[0];
  if (!is_float(x.dtype) || x.shape.rank() != 3)
    throw std::invalid_argument("input x must be f32 or f16 [C, H, W], got " + x.str());
  const int64_t ho = p_.out_h(x.shape[1]), wo = p_.out_w(x.shape[2]);
  if (ho <= 0 || wo <= 0)
    throw std::invalid_argument("input x " + x.shape.str() + " is smaller than the " + p_.str() +
                                " window");
  checked_i32(x.shape.numel(), "input elements");
  checked_i32(x.shape[0] * ho * wo, "output elements");
  return {TensorDesc{Shape{x.shape[0], ho, wo}, x.dtype}};
}

void MaxPool2dOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                         const std::vector<BoundTensor>& out) const {
  const Shape& xs = in[0].desc.shape;
  const Shape& ys = out[0].desc.shape;
  struct Push {
    int32_t h, w, ho, wo, sh, sw, ph, pw, dh, dw;
    PVN3D_PUSH_FIELDS(Push, h, w, ho, wo, sh, sw, ph, pw, dh, dw)
  } push{checked_i32(xs[1], "H"),
         checked_i32(xs[2], "W"),
         checked_i32(ys[1], "Ho"),
         checked_i32(ys[2], "Wo"),
         checked_i32(p_.stride_h, "stride_h"),
         checked_i32(p_.stride_w, "stride_w"),
         checked_i32(p_.pad_h, "pad_h"),
         checked_i32(p_.pad_w, "pad_w"),
         checked_i32(p_.dilation_h, "dilation_h"),
         checked_i32(p_.dilation_w, "dilation_w")};
  SpecConstants spec;
  spec.set(0, kLocal)
      .set_int(1, checked_i32(p_.kernel_h, "kernel_h"))
      .set_int(2, checked_i32(p_.kernel_w, "kernel_w"));
  const Pipeline& pipe = rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::maxpool2d,
                                                     shaders::maxpool2d_fp16, "maxpool2d"),
                                      spec);
  const VkFormat x_format = feature_texel_format(in[0].desc.dtype, 1);
  if (!rec.texel_buffer_fits(x_format, static_cast<uint64_t>(xs.numel())))
    throw std::invalid_argument("input " + xs.str() + " is too large for a texel buffer here");
  const Binding bindings[] = {Binding::texel_read(in[0], x_format), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push, image_grid(ys, kLocal, rec.device().limits));
}

TensorId add_maxpool2d(Graph& g, const std::string& name, TensorId x, const Pool2dParams& params) {
  return g.add1(name, std::make_shared<MaxPool2dOp>(params), {x});
}

std::vector<float> maxpool2d_reference(std::span<const float> x, int64_t c, int64_t h, int64_t w,
                                       const Pool2dParams& p) {
  const int64_t ho = p.out_h(h), wo = p.out_w(w);
  std::vector<float> out(static_cast<size_t>(c * ho * wo));
  for (int64_t ch = 0; ch < c; ++ch)
    for (int64_t oy = 0; oy < ho; ++oy)
      for (int64_t ox = 0; ox < wo; ++ox) {
        float m = -std::numeric_limits<float>::infinity();
        for (int64_t ky = 0; ky < p.kernel_h; ++ky) {
          const int64_t iy = oy * p.stride_h - p.pad_h + ky * p.dilation_h;
          if (iy < 0 || iy >= h) continue;
          for (int64_t kx = 0; kx < p.kernel_w; ++kx) {
            const int64_t ix = ox * p.stride_w - p.pad_w + kx * p.dilation_w;
            if (ix < 0 || ix >= w) continue;
            const float v = x[(ch * h + iy) * w + ix];
            if (v > m || std::isnan(v)) m = v;
          }
        }
        out[(ch * ho + oy) * wo + ox] = m;
      }
  return out;
}

}  // namespace pvn3d::kernels
