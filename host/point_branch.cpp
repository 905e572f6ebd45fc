#include "host/point_branch.h"

#include "host/shared_mlp.h"

#include <stdexcept>

#include "kernels/ball_query.h"
#include "kernels/broadcast_points.h"
#include "kernels/convert_features.h"
#include "kernels/group_points.h"
#include "kernels/reduce_max_groups.h"
#include "kernels/three_interpolate.h"
#include "kernels/three_nn.h"
#include "runtime/error.h"

namespace pvn3d {

namespace {

// Rows [row0, row0 + rows) of a [*, n] tensor.
TensorId rows_of(Graph& g, const std::string& name, TensorId base, int64_t row0, int64_t rows,
                 int64_t n) {
  return g.view(name, base, row0 * n, TensorDesc{Shape{rows, n}, g.desc(base).dtype});
}

}  // namespace

PointBranch add_point_branch(Graph& g, const NetworkConfig& config, const WeightStore& weights,
                             TensorId cloud, TensorId into, PointBranchOptions options) {
  const PointNetConfig& pn = config.pointnet;
  const int64_t n = config.num_points;
  const int64_t in_features = pn.input_features;
  const TensorDesc want = f32({3 + in_features, n});
  if (g.desc(cloud) != want)
    throw GraphError("point branch: the cloud must be " + want.str() + " (xyz and " +
                     std::to_string(in_features) + " features per point), got " +
                     g.desc(cloud).str());
  const std::string root = "pointnet2";
  const DType ft = options.features;
  if (!is_float(ft))
    throw GraphError(std::string("point branch: features are f32 or f16, not ") + dtype_name(ft));
  const size_t levels = pn.sa.size();

  // The FP inputs [interpolated, skip], declared first: SA level i writes FP[i+1]'s skip rows.
  std::vector<int64_t> level_points = {n};
  for (const SaConfig& sa : pn.sa)
    level_points.push_back(sa.npoint);
  std::vector<TensorId> fp_input(levels);
  for (size_t i = 0; i < levels; ++i)
    fp_input[i] = g.tensor(root + ".FP_modules." + std::to_string(i) + ".input",
                           TensorDesc{Shape{pn.fp_in_channels(i), level_points[i]}, ft});
  auto interpolated_rows = [&](size_t i) {
    return static_cast<int64_t>(i + 1 < levels ? pn.fp[i + 1].back() : pn.sa.back().out_channels());
  };

  PointBranch out;
  const TensorId cloud_xyz = g.view(root + ".xyz", cloud, 0, f32({3, n}));
  TensorId xyz = cloud_xyz;
  const TensorId cloud_features = g.view(root + ".features", cloud, 3 * n, f32({in_features, n}));
  // The cloud's features in the branch's precision (the f32 view itself in fp32 plans).
  TensorId features =
      kernels::add_convert_features(g, root + ".features_" + dtype_name(ft), cloud_features, ft);
  const TensorId input_features = features;
  int64_t channels = in_features;
  for (size_t i = 0; i < levels; ++i) {
    const SaConfig& sa = pn.sa[i];
    const std::string p = root + ".SA_modules." + std::to_string(i);
    const kernels::FpsResult fps =
        kernels::add_furthest_point_sample(g, p + ".fps", xyz, sa.npoint, options.fps);
    std::vector<kernels::BallQueryScale> scales;
    for (const SaScaleConfig& s : sa.scales)
      scales.push_back({s.radius, s.nsample});
    const TensorId ball =
        kernels::add_ball_query(g, p + ".ball_query", xyz, fps.centres, scales, options.ball_query);
    const std::vector<int64_t> offsets = kernels::ball_query_offsets(scales);

    // The level's output: FP[i+1]'s skip rows, or (last level) a tensor of its own.
    const int64_t out_channels = sa.out_channels();
    const TensorId level_out =
        i + 1 < levels ? rows_of(g, p + ".out", fp_input[i + 1], interpolated_rows(i + 1),
                                 out_channels, sa.npoint)
                       : g.tensor(p + ".out", TensorDesc{Shape{out_channels, sa.npoint}, ft});
    int64_t row = 0;
    for (size_t s = 0; s < sa.scales.size(); ++s) {
      const SaScaleConfig& sc = sa.scales[s];
      const std::string ps = p + ".mlps." + std::to_string(s);
      const TensorId grouped = kernels::add_group_points(g, ps + ".group", xyz, features,
                                                         fps.centres, ball, offsets[s], sc.nsample);
      const TensorId mlp = add_shared_mlp(g, weights, ps, grouped, 3 + channels, sc.mlp, {});
      const int64_t width = sc.mlp.back();
      kernels::add_reduce_max_groups(g, ps + ".max", mlp,
                                     rows_of(g, ps + ".max_out", level_out, row, width, sa.npoint));
      row += width;
    }
    out.fps_idx.push_back(fps.idx);
    out.ball_idx.push_back(ball);
    out.centres.push_back(fps.centres);
    out.sa_features.push_back(level_out);
    xyz = fps.centres;
    features = level_out;
    channels = out_channels;
  }

  // FP[0]'s skip is the raw input features: a graph input cannot be written into, so copy it
  // (in fp16 plans, copy their converted form).
  kernels::add_broadcast_points(g, root + ".FP_modules.0.skip", input_features, n,
                                rows_of(g, root + ".FP_modules.0.skip_rows", fp_input[0],
                                        interpolated_rows(0), in_features, n));

  out.fp_features.resize(levels);
  TensorId known_features = out.sa_features.back();
  for (size_t step = 0; step < levels; ++step) {
    const size_t i = levels - 1 - step;
    const std::string p = root + ".FP_modules." + std::to_string(i);
    const TensorId unknown = i == 0 ? cloud_xyz : out.centres[i - 1];
    const kernels::ThreeNnResult nn =
        kernels::add_three_nn(g, p + ".three_nn", unknown, out.centres[i]);
    kernels::add_three_interpolate(
        g, p + ".interpolate", known_features, nn.idx, nn.weight,
        rows_of(g, p + ".interpolated", fp_input[i], 0, interpolated_rows(i), level_points[i]));
    known_features = add_shared_mlp(g, weights, p + ".mlp", fp_input[i], pn.fp_in_channels(i),
                                    pn.fp[i], i == 0 ? into : TensorId{});
    out.fp_features[i] = known_features;
  }
  out.features = known_features;
  return out;
}

}  // namespace pvn3d
