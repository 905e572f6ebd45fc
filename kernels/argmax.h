// argmax over the channel dimension of a C x N tensor (the segmentation logits): labels [N] i32,
// ties to the lowest channel.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class ArgmaxOp : public Op {
 public:
  std::string type() const override { return "argmax"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;
};

TensorId add_argmax(Graph& g, const std::string& name, TensorId logits);

std::vector<int32_t> argmax_reference(std::span<const float> logits, int64_t classes, int64_t n);

}  // namespace pvn3d::kernels
