// fill_depth: YCB depth completion (docs/pvn3d-notes.md 3.2), ip_basic's fill_in_multiscale as
// PVN3D runs it (bs_utils.fill_missing: max_depth 3 m, no extrapolation, bilateral blur), on the
// device: invert, multi-scale cross dilations by depth band, 5x5 closing, 5x5 median, the top
// mask, a 9x9 hole fill, six 5x5 fills, a 5x5 median, a bilateral filter, invert back. Input and
// output are [H, W] metres (PVN3D converts to metres and back around it; this keeps metres).
// Differences from OpenCV: the bilateral filter's colour weight uses exp directly where OpenCV
// interpolates a table.
//
// Outputs: 0 the filled depth [H, W]; 1, 2 two [H, W] scratch images; 3 the top rows [W] i32.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class FillDepthOp : public Op {
 public:
  explicit FillDepthOp(float max_depth = 3.0f);
  std::string type() const override { return "fill_depth"; }
  size_t num_outputs() const override { return 4; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  float max_depth_;
};

TensorId add_fill_depth(Graph& g, const std::string& name, TensorId depth, float max_depth = 3.0f);

// A literal transcription of fill_in_multiscale (numpy + OpenCV semantics), exact exp.
std::vector<float> fill_depth_reference(std::span<const float> depth, int64_t height, int64_t width,
                                        float max_depth = 3.0f);

}  // namespace pvn3d::kernels
