#include "host/network.h"

#include "kernels/convert_features.h"
#include "runtime/error.h"

namespace pvn3d {

namespace {

void expect(const Graph& g, TensorId t, const TensorDesc& want, const char* what) {
  const TensorDesc& got = g.desc(t);
  if (got != want)
    throw GraphError(std::string("network input '") + what + "' must be " + want.str() + ", got " +
                     got.str());
}

}  // namespace

NetworkOptions network_options_for(const Context& ctx, kernels::Precision precision) {
  NetworkOptions options;
  options.features = kernels::feature_dtype(precision, ctx.info());
  const std::string conv = ctx.variant_override("conv");
  if (!conv.empty()) options.rgb.conv.prefer = kernels::parse_conv_algorithm(conv);
  return options;
}

NetworkTensors build_network(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                             TensorId rgb, TensorId cloud, TensorId choose,
                             const NetworkOptions& options) {
  const int64_t n = config.num_points;
  expect(g, rgb, f32({3, config.height, config.width}), "rgb");
  expect(g, cloud, f32({3 + config.pointnet.input_features, n}), "cloud");
  expect(g, choose, i32({n}), "choose");

  const DType ft = options.features;
  if (!is_float(ft))
    throw GraphError(std::string("network features are f32 or f16, not ") + dtype_name(ft));
  NetworkTensors t;
  const FusionInput slots = declare_fusion_input(g, config, options.global, ft);
  const TensorId image =
      kernels::add_convert_features(g, "rgb_" + std::string(dtype_name(ft)), rgb, ft);
  t.rgb_emb =
      build_rgb_branch_at_points(g, config, weights, image, choose, options.rgb, slots.rgb_emb);
  PointBranchOptions points = options.points;
  points.features = ft;
  t.points = add_point_branch(g, config, weights, cloud, slots.point_emb, points);
  t.fusion = add_dense_fusion(g, config, weights, slots);
  t.heads = add_heads(g, config, weights, t.fusion);
  // Voting reads the heads as f32.
  t.heads.seg = kernels::add_convert_features(g, "SEG_layer.f32", t.heads.seg, DType::kF32);
  t.heads.kp = kernels::add_convert_features(g, "KpOF_layer.f32", t.heads.kp, DType::kF32);
  t.heads.ctr = kernels::add_convert_features(g, "CtrOf_layer.f32", t.heads.ctr, DType::kF32);
  return t;
}

}  // namespace pvn3d
