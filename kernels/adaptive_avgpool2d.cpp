#include "kernels/adaptive_avgpool2d.h"

#include <array>
#include <memory>
#include <stdexcept>

#include "kernels/loop_budget.h"
#include "kernels/precision.h"
#include "kernels/shaders.h"
#include "kernels/tensor_checks.h"

namespace pvn3d::kernels {

namespace {

constexpr uint32_t kLocal = 64;

}  // namespace

int64_t adaptive_bin_start(int64_t i, int64_t bins, int64_t length) {
  return i * length / bins;  // floor: all operands are non-negative
}

int64_t adaptive_bin_end(int64_t i, int64_t bins, int64_t length) {
  return ((i + 1) * length + bins - 1) / bins;  // ceil
}

AdaptiveAvgPool2dOp::AdaptiveAvgPool2dOp(int64_t out_h, int64_t out_w)
    : out_h_(out_h), out_w_(out_w) {
  if (out_h <= 0 || out_w <= 0)
    throw std::invalid_argument("adaptive average pool output " + std::to_string(out_h) + " x " +
                                std::to_string(out_w) + " must be positive");
}

std::vector<TensorDesc> AdaptiveAvgPool2dOp::infer(const std::vector<TensorDesc>& in) const {
  expect_input_count(in, 1, "x");
  const TensorDesc& x = in[0];
  if (!is_float(x.dtype) || x.shape.rank() != 3 || x.shape[1] <= 0 || x.shape[2] <= 0)
    throw std::invalid_argument("input x must be f32 or f16 [C, H, W] with H, W >= 1, got " +
                                x.str());
  checked_i32(x.shape.numel(), "input elements");
  checked_i32(x.shape[0] * out_h_ * out_w_, "output elements");
  return {TensorDesc{Shape{x.shape[0], out_h_, out_w_}, x.dtype}};
}

void AdaptiveAvgPool2dOp::record(OpRecorder& rec, const std::vector<BoundTensor>& in,
                                 const std::vector<BoundTensor>& out) const {
  const Shape& xs = in[0].desc.shape;
  struct Push {
    int32_t count, h, w, oh, ow;
    PVN3D_PUSH_FIELDS(Push, count, h, w, oh, ow)
  } push{checked_i32(out[0].desc.shape.numel(), "outputs"), checked_i32(xs[1], "H"),
         checked_i32(xs[2], "W"), checked_i32(out_h_, "out_h"), checked_i32(out_w_, "out_w")};
  // The largest bin's rows, and its columns once per row.
  const int64_t bin_h = xs[1] / out_h_ + 2, bin_w = xs[2] / out_w_ + 2;
  expect_within_loop_budget(rec, static_cast<uint64_t>((bin_h + 1) * (bin_w + 1)),
                            "adaptive_avgpool2d of " + in[0].desc.str());
  const Pipeline& pipe =
      rec.pipeline(feature_shader(rec, in[0].desc.dtype, shaders::adaptive_avgpool2d,
                                  shaders::adaptive_avgpool2d_fp16, "adaptive_avgpool2d"),
                   SpecConstants().set(0, kLocal));
  const Binding bindings[] = {Binding::read(in[0]), Binding::write(out[0])};
  rec.dispatch(pipe, bindings, push,
               grid_1d(static_cast<uint64_t>(push.count), kLocal, rec.device().limits));
}

TensorId add_adaptive_avgpool2d(Graph& g, const std::string& name, TensorId x, int64_t out_h,
                                int64_t out_w) {
  return g.add1(name, std::make_shared<AdaptiveAvgPool2dOp>(out_h, out_w), {x});
}

std::vector<float> adaptive_avgpool2d_reference(std::span<const float> x, int64_t c, int64_t h,
                                                int64_t w, int64_t out_h, int64_t out_w) {
  std::vector<float> out(static_cast<size_t>(c * out_h * out_w));
  for (int64_t ch = 0; ch < c; ++ch)
    for (int64_t i = 0; i < out_h; ++i) {
      const int64_t y0 = adaptive_bin_start(i, out_h, h), y1 = adaptive_bin_end(i, out_h, h);
      for (int64_t j = 0; j < out_w; ++j) {
        const int64_t x0 = adaptive_bin_start(j, out_w, w), x1 = adaptive_bin_end(j, out_w, w);
        double sum = 0;
        for (int64_t y = y0; y < y1; ++y)
          for (int64_t xx = x0; xx < x1; ++xx)
            sum += x[(ch * h + y) * w + xx];
        out[(ch * out_h + i) * out_w + j] =
            static_cast<float>(sum / static_cast<double>((y1 - y0) * (x1 - x0)));
      }
    }
  return out;
}

}  // namespace pvn3d::kernels
