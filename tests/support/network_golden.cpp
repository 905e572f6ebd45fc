#include "tests/support/network_golden.h"

#include <gtest/gtest.h>

#include "host/model_file.h"
#include "host/network.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/golden.h"
#include "tests/support/point_clouds.h"

namespace pvn3d::test {

void expect_network_matches_golden(Context& ctx, const std::filesystem::path& model_file,
                                   const std::filesystem::path& io_file, GlobalFeature mode,
                                   const std::string& tag) {
  const Model model = load_model(model_file.string());
  const GoldenTensors io(io_file);
  const NetworkConfig& c = model.config;

  Graph g;
  const TensorId rgb = g.input("rgb", f32({3, c.height, c.width}));
  const TensorId cloud = g.input("cloud", f32({3 + c.pointnet.input_features, c.num_points}));
  const TensorId choose = g.input("choose", i32({c.num_points}));
  NetworkOptions options;
  options.global = mode;
  const NetworkTensors net = build_network(g, c, model.weights, rgb, cloud, choose, options);
  std::vector<std::string> floats = {"rgb_emb", "point_feat", "seg", "kp", "ctr"};
  std::vector<std::string> indices;
  g.output("rgb_emb", net.rgb_emb);
  g.output("point_feat", net.points.features);
  g.output("seg", net.heads.seg);
  g.output("kp", net.heads.kp);
  g.output("ctr", net.heads.ctr);
  const size_t levels = c.pointnet.sa.size();
  for (size_t i = 0; i < levels; ++i) {
    const std::string level = "sa" + std::to_string(i + 1);
    g.output(level + "_fps_idx", net.points.fps_idx[i]);
    indices.push_back(level + "_fps_idx");
    g.output(level + "_features", net.points.sa_features[i]);
    floats.push_back(level + "_features");
  }
  for (size_t i = 1; i < levels; ++i) {
    const std::string fp = "fp" + std::to_string(i) + "_features";
    g.output(fp, net.points.fp_features[i]);
    floats.push_back(fp);
  }
  g.output("sa1_ball_idx", net.points.ball_idx[0]);

  Plan plan(ctx, g);
  plan.set_input("rgb", io.f32("rgb"));
  plan.set_input("cloud", io.f32("cloud"));
  plan.set_input("choose", io.i32("choose"));
  plan.run();

  for (const std::string& name : indices) {
    const std::vector<int32_t> got = read_i32(plan, name), want = io.i32(name);
    std::printf("[conformance] %-60s indices %s\n", (tag + name).c_str(),
                index_diff(got, want).c_str());
    EXPECT_EQ(got, want) << tag + name;
  }
  // SA1's ball query holds both scales side by side: [npoint, nsample0 + nsample1].
  const SaConfig& sa1 = c.pointnet.sa[0];
  const std::vector<int32_t> ball = read_i32(plan, "sa1_ball_idx");
  int64_t first = 0;
  const int64_t total = static_cast<int64_t>(ball.size()) / sa1.npoint;
  for (size_t s = 0; s < sa1.scales.size(); ++s) {
    const std::string name = "sa1_ball_idx" + std::to_string(s);
    std::vector<int32_t> got;
    for (int64_t r = 0; r < sa1.npoint; ++r)
      for (int64_t k = 0; k < sa1.scales[s].nsample; ++k)
        got.push_back(ball[r * total + first + k]);
    first += sa1.scales[s].nsample;
    if (!io.has(name)) continue;
    std::printf("[conformance] %-60s indices %s\n", (tag + name).c_str(),
                index_diff(got, io.i32(name)).c_str());
    EXPECT_EQ(got, io.i32(name)) << tag + name;
  }
  for (const std::string& name : floats) {
    if (!io.has(name)) continue;  // large intermediates are left out of the full-size data
    PVN3D_EXPECT_CONFORMS(tag + name, plan.output(name), io.f32(name));
  }
}

}  // namespace pvn3d::test
