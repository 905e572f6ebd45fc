// Preprocessor end to end on the device: the 9 x N cloud, choose, the image tensor
// and the frame info against the chain of CPU references, for both normal modes and both
// channel orders; bad frames and unusable ones.
#include <gtest/gtest.h>

#include <random>

#include "host/preprocess/preprocessor.h"
#include "kernels/fill_depth.h"
#include "kernels/knn_normals.h"
#include "kernels/sample_points.h"
#include "runtime/plan.h"
#include "tests/support/compare.h"
#include "tests/support/depth_scene.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

using namespace kernels;
using preprocess::Preprocessor;

struct Frame {
  DepthScene scene;
  std::vector<uint8_t> rgb;
};

Frame make_frame(const NetworkConfig& c, double holes) {
  Frame f{make_depth_scene(c.height, c.width, 31, holes), {}};
  std::mt19937 rng(2);
  f.rgb.resize(3 * c.height * c.width);
  for (auto& b : f.rgb)
    b = static_cast<uint8_t>(rng());
  return f;
}

struct Reference {
  std::vector<float> cloud, rgb;
  std::vector<int32_t> choose, info;
};

Reference reference(const NetworkConfig& c, const InputSpec& spec, const Frame& f,
                    const std::vector<int32_t>& order) {
  const int64_t h = c.height, w = c.width, p = h * w;
  const auto cam = camera_tensor(f.scene.k, f.scene.depth_scale);
  std::vector<float> raw(f.scene.raw.begin(), f.scene.raw.end());
  auto metres = depth_to_metres_reference(raw, cam);
  if (spec.fill_depth_holes) metres = fill_depth_reference(metres, h, w);
  const auto xyz = backproject_reference(metres, h, w, cam);
  const auto s = sample_points_reference(xyz, order, c.num_points, spec.min_points);
  KnnNormalsOptions no;
  no.sampled = spec.normals == NormalsMode::kSampled;
  const auto normals = knn_normals_reference(xyz, s.choose, h, w, no);
  Reference r;
  r.rgb = unpack_rgb_reference(f.rgb, p, spec.channel_order == ChannelOrder::kBgr);
  r.cloud = assemble_cloud_reference(xyz, r.rgb, normals, s.choose);
  r.choose = s.choose;
  r.info = s.info;
  return r;
}

struct Outputs {
  std::vector<float> cloud, rgb, xyz;
  std::vector<int32_t> choose, normal_stats;
  preprocess::FrameInfo info;
};

Outputs run(Context& ctx, const NetworkConfig& c, const InputSpec& spec, const Frame& f,
            std::vector<int32_t>* order) {
  Preprocessor pre(c, spec);
  Graph g;
  const auto t = pre.build(g);
  g.output("cloud", t.cloud);
  g.output("rgb", t.rgb);
  g.output("xyz", t.xyz);
  g.output("choose", t.choose);
  g.output("normal_stats", t.normal_stats);
  Plan plan(ctx, g);
  pre.initialize(plan);
  pre.set_frame(plan, f.rgb, f.scene.raw, f.scene.k, f.scene.depth_scale);
  plan.run();
  *order = pre.sample_order();
  return {plan.output("cloud"),
          plan.output("rgb"),
          plan.output("xyz"),
          output_i32(plan, "choose"),
          output_i32(plan, "normal_stats"),
          pre.read_info(plan)};
}

TEST_F(DeviceTest, PreprocessorMatchesTheReferenceChain) {
  const NetworkConfig c = NetworkConfig::tiny(4);
  const Frame f = make_frame(c, 0.05);
  // YCB: RGB, hole filling, full-cloud normals; LineMOD: BGR, sampled normals; and the mixes.
  for (NormalsMode normals : {NormalsMode::kFullCloud, NormalsMode::kSampled}) {
    for (ChannelOrder order : {ChannelOrder::kRgb, ChannelOrder::kBgr}) {
      InputSpec spec;
      spec.normals = normals;
      spec.channel_order = order;
      spec.fill_depth_holes = (normals == NormalsMode::kFullCloud) == (order == ChannelOrder::kRgb);
      const std::string tag = std::string(normals == NormalsMode::kSampled ? "sampled" : "full") +
                              (order == ChannelOrder::kBgr ? "_bgr" : "_rgb") +
                              (spec.fill_depth_holes ? "_filled" : "");
      std::vector<int32_t> perm;
      const Outputs got = run(ctx(), c, spec, f, &perm);
      const Reference want = reference(c, spec, f, perm);
      PVN3D_EXPECT_EXACT("preprocess_" + tag + ".choose", got.choose, want.choose);
      PVN3D_EXPECT_CONFORMS("preprocess_" + tag + ".cloud", got.cloud, want.cloud);
      PVN3D_EXPECT_CONFORMS("preprocess_" + tag + ".rgb", got.rgb, want.rgb);
      const std::vector<float> xyz(want.cloud.begin(), want.cloud.begin() + 3 * c.num_points);
      PVN3D_EXPECT_CONFORMS("preprocess_" + tag + ".xyz", got.xyz, xyz);
      EXPECT_TRUE(got.info.usable) << tag;
      EXPECT_EQ(got.info.valid_points, want.info[0]) << tag;
      EXPECT_EQ(got.normal_stats[0], 0) << tag << ": normals not proven exact";
      EXPECT_EQ(got.info.approximate_normals, 0) << tag;
    }
  }
}

TEST_F(DeviceTest, PreprocessorReportsTooFewPoints) {
  const NetworkConfig c = NetworkConfig::tiny(4);
  const Frame f = make_frame(c, 0.95);  // ~150 of 3072 pixels keep their depth
  std::vector<int32_t> perm;
  const Outputs got = run(ctx(), c, InputSpec{}, f, &perm);
  EXPECT_FALSE(got.info.usable);
  EXPECT_LT(got.info.valid_points, 400);
  EXPECT_NE(got.info.reason.find("at least 400"), std::string::npos) << got.info.reason;
}

TEST_F(DeviceTest, PreprocessorRejectsBadFrames) {
  const NetworkConfig c = NetworkConfig::tiny(4);
  const Frame f = make_frame(c, 0.05);
  Preprocessor pre(c, InputSpec{});
  Graph g;
  pre.build(g);
  Plan plan(ctx(), g);
  pre.initialize(plan);
  EXPECT_THROW(pre.set_frame(plan, f.rgb, f.scene.raw, {0, 100, 30, 20}, 1000),
               std::invalid_argument);
  EXPECT_THROW(pre.set_frame(plan, f.rgb, f.scene.raw, f.scene.k, -1), std::invalid_argument);
  const std::vector<uint8_t> short_rgb(10);
  EXPECT_THROW(pre.set_frame(plan, short_rgb, f.scene.raw, f.scene.k, 1000), std::invalid_argument);
  const std::vector<uint16_t> short_depth(10);
  EXPECT_THROW(pre.set_frame(plan, f.rgb, short_depth, f.scene.k, 1000), std::invalid_argument);
  InputSpec bad;
  bad.min_points = -1;
  EXPECT_THROW(Preprocessor(c, bad), std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d::test
