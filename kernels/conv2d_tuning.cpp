#include "kernels/conv2d_tuning.h"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <vector>

#include "kernels/variant_timing.h"
#include "runtime/plan.h"

namespace pvn3d::kernels {

int64_t conv2d_tuning_rows(const Conv2dParams& p, int64_t h, int64_t w) {
  constexpr int64_t kMaxPixels = 4096;
  const int64_t out_rows = std::max<int64_t>(1, kMaxPixels / std::max<int64_t>(1, p.out_w(w)));
  // The input rows the first out_rows output rows read, padding included, minus the padding
  // above (the band starts at the image's first row, as the layer does).
  const int64_t rows = (out_rows - 1) * p.stride_h + (p.kernel_h - 1) * p.dilation_h + 1 - p.pad_h;
  return std::clamp<int64_t>(rows, 1, h);
}

double time_conv2d_variant(Context& ctx, const Conv2dParams& p, int64_t h, int64_t w,
                           Conv2dVariant variant, DType features, int reps) {
  if (variant == Conv2dVariant::kAuto)
    throw std::invalid_argument("time_conv2d_variant: name a variant, not auto");
  // Values do not change the time (no denormals, no data-dependent control flow).
  const std::vector<float> weight(static_cast<size_t>(p.out_channels * p.gemm_k()), 0.01f);
  const std::vector<float> bias(static_cast<size_t>(p.out_channels), 0.5f);
  const std::vector<float> slope = {0.25f};
  Graph g;
  const TensorId x = g.input("x", TensorDesc{Shape{p.in_channels, h, w}, features});
  const int64_t ho = p.out_h(h), wo = p.out_w(w);
  const TensorId residual =
      p.residual ? g.input("residual", TensorDesc{Shape{p.out_channels, ho, wo}, features})
                 : TensorId{};
  Conv2dWeights cw{weight, bias, {}};
  if (p.activation == Activation::kPrelu) cw.slope = slope;
  g.output("y", add_conv2d(g, "conv", x, p, cw, residual, {},
                           {.algorithm = ConvAlgorithm::kDirect, .variant = variant}));
  PlanOptions options;
  options.profile = true;
  Plan plan(ctx, std::move(g), options);
  plan.set_input("x", std::vector<float>(static_cast<size_t>(p.in_channels * h * w), 0.25f));
  if (p.residual)
    plan.set_input("residual",
                   std::vector<float>(static_cast<size_t>(p.out_channels * ho * wo), 0.125f));
  return fastest_profiled_run_ms(plan, reps);
}

}  // namespace pvn3d::kernels
