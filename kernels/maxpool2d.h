// 2-D max pooling over a C x H x W image, PyTorch's MaxPool2d (ceil_mode=False): the padding is
// -inf (a padded position never wins), a NaN in the window wins, and the padding may be at most
// half the kernel so every window holds at least one real element.
//   out = floor((in + 2 * pad - dilation * (kernel - 1) - 1) / stride) + 1
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

struct Pool2dParams {
  int64_t kernel_h = 3, kernel_w = 3;
  int64_t stride_h = 2, stride_w = 2;
  int64_t pad_h = 1, pad_w = 1;
  int64_t dilation_h = 1, dilation_w = 1;

  static Pool2dParams square(int64_t kernel, int64_t stride, int64_t pad, int64_t dilation = 1);
  int64_t out_h(int64_t h) const;
  int64_t out_w(int64_t w) const;
  // Throws std::invalid_argument naming the field (non-positive sizes, padding over half the
  // kernel as PyTorch refuses it).
  void validate() const;
  std::string str() const;  // "k3x3 s2x2 p1x1 d1x1"
};

class MaxPool2dOp : public Op {
 public:
  explicit MaxPool2dOp(Pool2dParams params);
  std::string type() const override { return "maxpool2d"; }
  // Input: x [C, H, W]. Output: [C, Ho, Wo].
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  Pool2dParams p_;
};

TensorId add_maxpool2d(Graph& g, const std::string& name, TensorId x, const Pool2dParams& params);

// CPU reference: x is [c, h, w].
std::vector<float> maxpool2d_reference(std::span<const float> x, int64_t c, int64_t h, int64_t w,
                                       const Pool2dParams& p);

}  // namespace pvn3d::kernels
