// Feature precision conversion: an f32 tensor to f16 (round to nearest even) or f16 to f32
// (exact). An fp16 plan converts where its features begin (the image and the point features the
// network reads) and where they end (the heads' outputs, which voting reads as f32); in between
// every op keeps the features' dtype (kernels/precision.h).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class ConvertFeaturesOp : public Op {
 public:
  // `to`: kF16 (the input must be f32) or kF32 (the input must be f16).
  explicit ConvertFeaturesOp(DType to);
  std::string type() const override;
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  DType to_;
};

// `x` as `to`: `x` itself when it already is (a GraphError when `into` is valid then: that is a
// copy), else a conversion node writing a new tensor or `into`.
TensorId add_convert_features(Graph& g, const std::string& name, TensorId x, DType to,
                              TensorId into = {});

}  // namespace pvn3d::kernels
