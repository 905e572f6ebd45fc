// Preprocessor: PVN3D's input preprocessing (docs/pvn3d-notes.md section 3) as graph nodes.
//
//   rgb  H x W x 3 u8 --unpack_rgb--> [3, H, W] f32 0-255 in the model's channel order (the CNN
//                                      input, and the points' colours)
//   depth u16 (or f32) --depth_to_metres--> [H, W] metres [--fill_depth: YCB's ip_basic hole
//        filling, when the InputSpec asks for it] --backproject (K)--> [3, H, W] points
//        --sample_points--> N pixels (a uniform random subset in raster order, or wrap-padded)
//        --knn_normals--> normals (PCA of 50 neighbours: the full cloud or the sampled points,
//                         as the model's InputSpec says)
//        --assemble_cloud--> [9, N] xyz, colour, normals; choose [N] i32
//
// Frames of any size and layout (PreprocessOptions::max_frame_bytes > 0): the colour and depth
// bytes are streamed inputs of the plan (streamed_inputs()), copied per frame as they lie in
// memory, and resample_color / resample_depth (kernels/frame_resample.h) bring them to the model's
// size in place of unpack_rgb and depth_to_metres; set_frame_layout() writes their geometry and
// the intrinsics adjusted to the model's size.
//
// Per frame the host only uploads the image bytes, the depth and the camera tensor (intrinsics
// may change per frame); the sampling permutation is uploaded once (initialize()), so a frame's
// sample is a deterministic function of its valid pixels. Fewer valid points than the model's
// min_points (400) leave the result unusable; read_info() says so and why.
//
// Use: Preprocessor pre(config, model.input);  auto t = pre.build(graph);
//      ... network(t.rgb, t.cloud, t.choose) ... PostProcessor::build(graph, {..., t.xyz});
//      Plan plan(ctx, graph); pre.initialize(plan);
//      per frame: pre.set_frame(plan, rgb, depth, K, scale); plan.run(); pre.read_info(plan).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "host/model_file.h"
#include "host/network_config.h"
#include "kernels/camera.h"
#include "kernels/frame_resample.h"
#include "kernels/image_ops.h"
#include "runtime/graph.h"
#include "runtime/plan.h"

namespace pvn3d::preprocess {

struct PreprocessOptions {
  kernels::DepthFormat depth_format = kernels::DepthFormat::kU16;
  uint32_t sample_seed = 0;  // seeds the sampling permutation
  int normals_k = 50;
  // 0: frames come at the model's size, packed (set_frame()). > 0: frames come in any layout and
  // size that spans at most this many bytes, colour and depth each (set_frame_layout()).
  int64_t max_frame_bytes = 0;
  // Keeps the frame's depth at the model's size, in metres (before hole filling), as a plan
  // output for read_depth_metres(): what the pose confidence compares posed models with.
  bool output_depth_metres = false;
  // Frames come with a label image (u16 class ids, the frame's size; max_frame_bytes > 0): the
  // sampled points' labels are gathered from it (kernels/gather_labels.h) into
  // PreprocessTensors::labels, for voting within given masks instead of the predicted
  // segmentation. `classes` counts the background.
  bool frame_labels = false;
  int64_t classes = 0;
};

struct PreprocessTensors {
  TensorId rgb;           // [3, H, W] f32, 0-255, model channel order
  TensorId cloud;         // [9, N] f32: xyz, colour, normals
  TensorId xyz;           // [3, N] f32, a view of the cloud's first rows
  TensorId choose;        // [N] i32, flat pixel indices
  TensorId info;          // [4] i32, see read_info
  TensorId normal_stats;  // [4] i32, knn_normals' statistics
  // [N] i32, the sampled points' labels, with PreprocessOptions::frame_labels.
  std::optional<TensorId> labels;
};

struct FrameInfo {
  int valid_points = 0;
  bool usable = false;
  std::string reason;  // why not, when not
  // Normals whose neighbour search did not finish within the dispatches knn_normals recorded,
  // so are the PCA of the best neighbours found: 0 by construction (the op records enough
  // dispatches for the longest search any frame can need), reported rather than assumed.
  int approximate_normals = 0;
};

class Preprocessor {
 public:
  // Throws std::invalid_argument for a bad spec.
  Preprocessor(const NetworkConfig& config, const InputSpec& spec, PreprocessOptions options = {});

  PreprocessTensors build(Graph& g, const std::string& prefix = "input");

  // Once per plan.
  void initialize(Plan& plan) const;
  // Per frame; throws std::invalid_argument for bad intrinsics, scale or buffer sizes.
  void set_frame(Plan& plan, std::span<const uint8_t> rgb_hwc, std::span<const uint16_t> depth,
                 const kernels::Intrinsics& k, float depth_scale) const;
  void set_frame(Plan& plan, std::span<const uint8_t> rgb_hwc, std::span<const float> depth,
                 const kernels::Intrinsics& k, float depth_scale) const;
  FrameInfo read_info(const Plan& plan) const;
  // The observed depth at the model's size, [H * W] metres, 0 where there is no measurement.
  // Needs PreprocessOptions::output_depth_metres; throws std::logic_error otherwise.
  void read_depth_metres(const Plan& plan, std::vector<float>& metres) const;

  // Frames of any size (max_frame_bytes > 0). The streamed inputs for PlanOptions; the names the
  // frame's colour and depth bytes go to (Plan::stream_staging() or a StreamSource).
  std::vector<std::string> streamed_inputs() const;
  std::string color_frame_input() const { return name("color_frame"); }
  std::string depth_frame_input() const { return name("depth_frame"); }
  // With PreprocessOptions::frame_labels: the streamed input of the label image's bytes, and per
  // frame (after set_frame_layout) its layout, which must have the colour frame's size and
  // FramePixels::kDepthU16 values. Throws std::invalid_argument otherwise.
  std::string label_frame_input() const { return name("label_frame"); }
  void set_label_layout(Plan& plan, const kernels::FrameLayout& labels) const;
  // Per frame: the frames' layouts and the intrinsics at the frame's size; returns the
  // intrinsics at the model's size (those of the resampled images). Throws
  // std::invalid_argument for a layout the geometry cannot express, a frame larger than
  // max_frame_bytes, colour and depth of different sizes, or bad intrinsics.
  kernels::Intrinsics set_frame_layout(Plan& plan, const kernels::FrameLayout& color,
                                       const kernels::FrameLayout& depth,
                                       const kernels::Intrinsics& frame_k, float depth_scale) const;

  // The permutation initialize() uploads (tests reproduce the sample with it).
  const std::vector<int32_t>& sample_order() const { return order_; }
  int64_t height() const { return h_; }
  int64_t width() const { return w_; }

 private:
  void set_common(Plan& plan, std::span<const uint8_t> rgb_hwc, const kernels::Intrinsics& k,
                  float depth_scale) const;
  std::string name(const std::string& n) const { return prefix_ + "." + n; }

  int64_t h_, w_, n_;
  InputSpec spec_;
  PreprocessOptions options_;
  std::vector<int32_t> order_;
  std::string prefix_;
};

}  // namespace pvn3d::preprocess
