#include "host/preprocess/preprocessor.h"

#include <algorithm>
#include <stdexcept>

#include "kernels/fill_depth.h"
#include "kernels/gather_labels.h"
#include "kernels/knn_normals.h"
#include "kernels/sample_points.h"

namespace pvn3d::preprocess {

using namespace kernels;

Preprocessor::Preprocessor(const NetworkConfig& config, const InputSpec& spec,
                           PreprocessOptions options)
    : h_(config.height), w_(config.width), n_(config.num_points), spec_(spec), options_(options) {
  if (spec.min_points < 0) throw std::invalid_argument("min_points must be >= 0");
  order_ = random_sample_order(h_ * w_, options.sample_seed);
}

PreprocessTensors Preprocessor::build(Graph& g, const std::string& prefix) {
  prefix_ = prefix;
  PreprocessTensors t;
  const TensorId camera = g.input(name("camera"), f32({kCameraWords}));
  const TensorId order = g.input(name("sample_order"), i32({h_ * w_}));
  TensorId metres;
  if (options_.max_frame_bytes > 0) {
    const int64_t words = (options_.max_frame_bytes + 3) / 4;
    const TensorId color = g.input(color_frame_input(), i32({words}));
    const TensorId depth = g.input(depth_frame_input(), i32({words}));
    const TensorId color_geometry = g.input(name("color_geometry"), i32({kFrameWords}));
    const TensorId depth_geometry = g.input(name("depth_geometry"), i32({kFrameWords}));
    t.rgb = add_resample_color(g, name("image"), color, color_geometry, h_, w_);
    metres = add_resample_depth(g, name("metres"), depth, depth_geometry, camera, h_, w_);
  } else {
    const TensorId bytes = g.input(name("rgb"), i32({packed_rgb_words(h_, w_)}));
    const TensorId raw = options_.depth_format == DepthFormat::kU16
                             ? g.input(name("depth"), i32({packed_depth_words(h_, w_)}))
                             : g.input(name("depth"), f32({h_, w_}));
    t.rgb =
        add_unpack_rgb(g, name("image"), bytes, h_, w_, spec_.channel_order == ChannelOrder::kBgr);
    metres = add_depth_to_metres(g, name("metres"), raw, camera, h_, w_, options_.depth_format);
  }
  if (options_.output_depth_metres) g.output(name("depth_metres"), metres);
  if (spec_.fill_depth_holes) metres = add_fill_depth(g, name("filled"), metres);
  const TensorId points = add_backproject(g, name("points"), metres, camera);
  const SampledPoints s = add_sample_points(g, name("sample"), points, order, n_, spec_.min_points);
  KnnNormalsOptions no;
  no.k = options_.normals_k;
  no.sampled = spec_.normals == NormalsMode::kSampled;
  // Only the sampled points' normals reach the cloud: they are the queries.
  const Normals normals = add_knn_normals(g, name("normals"), points, s.choose, no);
  t.cloud = add_assemble_cloud(g, name("cloud"), points, t.rgb, normals.normals, s.choose);
  t.xyz = g.view(name("xyz"), t.cloud, 0, f32({3, n_}));
  t.choose = s.choose;
  t.info = s.info;
  t.normal_stats = normals.stats;
  if (options_.frame_labels) {
    if (options_.max_frame_bytes <= 0)
      throw std::invalid_argument("frame labels need frames of any size (max_frame_bytes > 0)");
    const TensorId labels = g.input(label_frame_input(), i32({(options_.max_frame_bytes + 3) / 4}));
    const TensorId geometry = g.input(name("label_geometry"), i32({kFrameWords}));
    t.labels =
        add_gather_labels(g, name("labels"), labels, geometry, s.choose, h_, w_, options_.classes);
  }
  g.output(name("info"), s.info);
  g.output(name("normal_stats"), normals.stats);
  return t;
}

void Preprocessor::initialize(Plan& plan) const {
  plan.set_input(name("sample_order"), order_);
}

void Preprocessor::set_common(Plan& plan, std::span<const uint8_t> rgb_hwc, const Intrinsics& k,
                              float depth_scale) const {
  if (static_cast<int64_t>(rgb_hwc.size()) != 3 * h_ * w_)
    throw std::invalid_argument("the colour image has " + std::to_string(rgb_hwc.size()) +
                                " bytes, the model wants " + std::to_string(h_) + " x " +
                                std::to_string(w_) + " x 3");
  const auto cam = camera_tensor(k, depth_scale);  // validates
  plan.set_input(name("camera"), cam);
  plan.set_input(name("rgb"), pack_bytes(rgb_hwc));
}

void Preprocessor::set_frame(Plan& plan, std::span<const uint8_t> rgb_hwc,
                             std::span<const uint16_t> depth, const Intrinsics& k,
                             float depth_scale) const {
  if (options_.depth_format != DepthFormat::kU16)
    throw std::invalid_argument("this preprocessor was built for f32 depth");
  if (static_cast<int64_t>(depth.size()) != h_ * w_)
    throw std::invalid_argument("the depth image has " + std::to_string(depth.size()) +
                                " pixels, the model wants " + std::to_string(h_ * w_));
  set_common(plan, rgb_hwc, k, depth_scale);
  plan.set_input(name("depth"), pack_u16(depth));
}

void Preprocessor::set_frame(Plan& plan, std::span<const uint8_t> rgb_hwc,
                             std::span<const float> depth, const Intrinsics& k,
                             float depth_scale) const {
  if (options_.depth_format != DepthFormat::kF32)
    throw std::invalid_argument("this preprocessor was built for u16 depth");
  if (static_cast<int64_t>(depth.size()) != h_ * w_)
    throw std::invalid_argument("the depth image has " + std::to_string(depth.size()) +
                                " pixels, the model wants " + std::to_string(h_ * w_));
  set_common(plan, rgb_hwc, k, depth_scale);
  plan.set_input(name("depth"), depth);
}

std::vector<std::string> Preprocessor::streamed_inputs() const {
  if (options_.max_frame_bytes <= 0) return {};
  if (options_.frame_labels) return {color_frame_input(), depth_frame_input(), label_frame_input()};
  return {color_frame_input(), depth_frame_input()};
}

void Preprocessor::set_label_layout(Plan& plan, const FrameLayout& labels) const {
  if (!options_.frame_labels)
    throw std::invalid_argument("this preprocessor was built without frame labels");
  if (labels.pixels != FramePixels::kDepthU16)
    throw std::invalid_argument("the label image must hold u16 class ids");
  if (labels.bytes() > options_.max_frame_bytes)
    throw std::invalid_argument(
        "the label image spans " + std::to_string(labels.bytes()) + " bytes, more than the " +
        std::to_string(options_.max_frame_bytes) + " this estimator was built for");
  plan.set_input(
      name("label_geometry"),
      frame_geometry_tensor(labels, frame_mapping(labels.width, labels.height, w_, h_), false));
}

kernels::Intrinsics Preprocessor::set_frame_layout(Plan& plan, const FrameLayout& color,
                                                   const FrameLayout& depth,
                                                   const Intrinsics& frame_k,
                                                   float depth_scale) const {
  if (options_.max_frame_bytes <= 0)
    throw std::invalid_argument("this preprocessor takes frames of the model's size only");
  if (color.width != depth.width || color.height != depth.height)
    throw std::invalid_argument("the colour image is " + std::to_string(color.width) + " x " +
                                std::to_string(color.height) + " but the depth image " +
                                std::to_string(depth.width) + " x " + std::to_string(depth.height));
  const FrameMapping m = frame_mapping(color.width, color.height, w_, h_);
  const auto color_geometry =
      frame_geometry_tensor(color, m, spec_.channel_order == ChannelOrder::kBgr);
  const auto depth_geometry = frame_geometry_tensor(depth, m, false);
  for (const auto& [layout, what] : {std::pair{&color, "colour"}, std::pair{&depth, "depth"}})
    if (layout->bytes() > options_.max_frame_bytes)
      throw std::invalid_argument(std::string("the ") + what + " image spans " +
                                  std::to_string(layout->bytes()) + " bytes, more than the " +
                                  std::to_string(options_.max_frame_bytes) +
                                  " this estimator was built for (EstimatorOptions::"
                                  "max_frame_pixels x 4)");
  validate_camera(frame_k, depth_scale);
  const Intrinsics model_k = model_intrinsics(m, frame_k);
  plan.set_input(name("camera"), camera_tensor(model_k, depth_scale));
  plan.set_input(name("color_geometry"), color_geometry);
  plan.set_input(name("depth_geometry"), depth_geometry);
  return model_k;
}

FrameInfo Preprocessor::read_info(const Plan& plan) const {
  std::vector<int32_t> info(kSampleInfoWords);
  plan.read_output(name("info"), info);
  std::vector<int32_t> stats(4);
  plan.read_output(name("normal_stats"), stats);
  FrameInfo f;
  f.approximate_normals = stats[0];
  f.valid_points = info[0];
  f.usable = info[1] == 0;
  if (!f.usable)
    f.reason = "only " + std::to_string(info[0]) + " pixels have depth; the model needs at least " +
               std::to_string(info[3]);
  return f;
}

void Preprocessor::read_depth_metres(const Plan& plan, std::vector<float>& metres) const {
  if (!options_.output_depth_metres)
    throw std::logic_error(
        "read_depth_metres: this preprocessor was built without "
        "PreprocessOptions::output_depth_metres");
  metres.resize(static_cast<size_t>(h_ * w_));
  plan.read_output(name("depth_metres"), metres);
}

}  // namespace pvn3d::preprocess
