// Adaptive 2-D average pooling to an out_h x out_w grid over a C x H x W image, PyTorch's
// AdaptiveAvgPool2d: output bin i along a side of length L covers input [floor(i L / s),
// ceil((i + 1) L / s)), so neighbouring bins overlap when s does not divide L (the PSP pools
// of 3 and 6 over 60 x 80 do), and the mean is over the bin's own element count.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

// [start, end) of bin `i` of `bins` over a side of `length` (PyTorch's start_index/end_index).
int64_t adaptive_bin_start(int64_t i, int64_t bins, int64_t length);
int64_t adaptive_bin_end(int64_t i, int64_t bins, int64_t length);

class AdaptiveAvgPool2dOp : public Op {
 public:
  AdaptiveAvgPool2dOp(int64_t out_h, int64_t out_w);
  std::string type() const override { return "adaptive_avgpool2d"; }
  // Input: x [C, H, W]. Output: [C, out_h, out_w].
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t out_h_, out_w_;
};

TensorId add_adaptive_avgpool2d(Graph& g, const std::string& name, TensorId x, int64_t out_h,
                                int64_t out_w);

// CPU reference (double sums): x is [c, h, w].
std::vector<float> adaptive_avgpool2d_reference(std::span<const float> x, int64_t c, int64_t h,
                                                int64_t w, int64_t out_h, int64_t out_w);

}  // namespace pvn3d::kernels
