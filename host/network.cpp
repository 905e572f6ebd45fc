#include "host/network.h"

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

NetworkOptions network_options_for(const Context& ctx) {
  NetworkOptions options;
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

  NetworkTensors t;
  const FusionInput slots = declare_fusion_input(g, config, options.global);
  t.rgb_emb =
      build_rgb_branch_at_points(g, config, weights, rgb, choose, options.rgb, slots.rgb_emb);
  t.points = add_point_branch(g, config, weights, cloud, slots.point_emb, options.points);
  t.fusion = add_dense_fusion(g, config, weights, slots);
  t.heads = add_heads(g, config, weights, t.fusion);
  return t;
}

}  // namespace pvn3d
