// Per-point class labels from a label image that comes with the camera frame (the dataset's
// ground-truth instance masks as class ids, for voting with "ground truth segmentation" as the
// PVN3D paper's Table 2 does): labels[n] is the u16 value of the frame pixel that model pixel
// choose[n] resamples to, by the nearest rule of resample_depth (kernels/frame_resample.h), so each
// sampled point takes the label of the very pixel its depth came from. Values >= classes and
// indices outside [0, H W) give 0, the background (the host refuses such label images before they
// get here; the device must not read out of bounds or invent a class either way).
//
// Inputs: the label image's bytes [words] i32 (u16 values, any even row stride), its geometry
// [kFrameWords] i32 (frame_geometry_tensor() of a FramePixels::kDepthU16 layout, the mapping of
// the colour and depth frames), choose [N] i32. Output: labels [N] i32, as argmax gives them.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

class GatherLabelsOp : public Op {
 public:
  GatherLabelsOp(int64_t height, int64_t width, int64_t classes)
      : h_(height), w_(width), classes_(classes) {}
  std::string type() const override { return "gather_labels"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  int64_t h_, w_, classes_;
};

// `height` x `width`: the model's size (choose indexes its pixels); `classes` with the background.
TensorId add_gather_labels(Graph& g, const std::string& name, TensorId frame, TensorId geometry,
                           TensorId choose, int64_t height, int64_t width, int64_t classes);

// CPU reference: the label image's bytes as the device sees them.
std::vector<int32_t> gather_labels_reference(std::span<const uint8_t> frame,
                                             std::span<const int32_t> geometry,
                                             std::span<const int32_t> choose, int64_t height,
                                             int64_t width, int64_t classes);

}  // namespace pvn3d::kernels
