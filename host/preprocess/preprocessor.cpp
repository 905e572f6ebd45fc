#include "host/preprocess/preprocessor.h"

#include <algorithm>
#include <stdexcept>

#include "kernels/fill_depth.h"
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
  const TensorId bytes = g.input(name("rgb"), i32({packed_rgb_words(h_, w_)}));
  const TensorId raw = options_.depth_format == DepthFormat::kU16
                           ? g.input(name("depth"), i32({packed_depth_words(h_, w_)}))
                           : g.input(name("depth"), f32({h_, w_}));
  const TensorId camera = g.input(name("camera"), f32({kCameraWords}));
  const TensorId order = g.input(name("sample_order"), i32({h_ * w_}));

  t.rgb =
      add_unpack_rgb(g, name("image"), bytes, h_, w_, spec_.channel_order == ChannelOrder::kBgr);
  TensorId metres =
      add_depth_to_metres(g, name("metres"), raw, camera, h_, w_, options_.depth_format);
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

}  // namespace pvn3d::preprocess
