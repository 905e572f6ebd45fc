#include "host/network_config.h"

#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "host/weights.h"
#include "kernels/group_by_label.h"
#include "runtime/graph.h"

namespace pvn3d {
namespace {

// Trainable parameters, as model.parameters() counts them: BatchNorm running statistics are
// buffers, not parameters.
int64_t count_params(const std::vector<WeightSpec>& specs, bool used_only) {
  int64_t n = 0;
  for (const auto& s : specs) {
    if (used_only && !s.used) continue;
    if (s.kind == WeightKind::kBnMean || s.kind == WeightKind::kBnVar) continue;
    int64_t e = 1;
    for (int64_t d : s.shape)
      e *= d;
    n += e;
  }
  return n;
}

TEST(NetworkConfig, FullMatchesTheOfficialSizes) {
  const NetworkConfig c = NetworkConfig::full();
  EXPECT_EQ(c.fused_channels(), 1792);
  EXPECT_EQ(c.point_feature_channels(), 128);
  EXPECT_EQ(c.pointnet.sa[0].out_channels(), 96);
  EXPECT_EQ(c.pointnet.fp_in_channels(3), 1536);
  EXPECT_EQ(c.pointnet.fp_in_channels(2), 768);
  EXPECT_EQ(c.pointnet.fp_in_channels(1), 608);
  EXPECT_EQ(c.pointnet.fp_in_channels(0), 262);
  // The parameter counts of docs/pvn3d-notes.md 4.6, computed there from the official layer shapes.
  const auto specs = expected_weights(c);
  EXPECT_EQ(count_params(specs, false), 39185800);
  EXPECT_EQ(count_params(specs, true), 38599924);
  EXPECT_EQ(count_params(expected_weights(NetworkConfig::full(2)), false), 39183220);
}

TEST(NetworkConfig, KeysFollowTheOfficialNames) {
  const auto specs = expected_weights(NetworkConfig::full());
  auto find = [&](const std::string& k) -> const WeightSpec* {
    for (const auto& s : specs)
      if (s.key == k) return &s;
    return nullptr;
  };
  ASSERT_NE(find("cnn.model.feats.conv1.weight"), nullptr);
  EXPECT_EQ(find("cnn.model.feats.conv1.weight")->shape, (std::vector<int64_t>{64, 3, 7, 7}));
  ASSERT_NE(find("cnn.model.feats.layer3.0.downsample.0.weight"), nullptr);
  EXPECT_EQ(find("cnn.model.feats.layer1.0.downsample.0.weight"), nullptr);
  EXPECT_EQ(find("cnn.model.psp.bottleneck.weight")->shape,
            (std::vector<int64_t>{1024, 2560, 1, 1}));
  EXPECT_EQ(find("cnn.model.up_1.conv.3.weight")->kind, WeightKind::kPrelu);
  EXPECT_EQ(find("pointnet2.SA_modules.0.mlps.0.layer0.conv.weight")->shape,
            (std::vector<int64_t>{16, 9, 1, 1}));
  EXPECT_EQ(find("pointnet2.FP_modules.0.mlp.layer0.conv.weight")->shape,
            (std::vector<int64_t>{128, 262, 1, 1}));
  EXPECT_EQ(find("KpOF_layer.2.conv.weight")->shape, (std::vector<int64_t>{256, 512, 1}));
  EXPECT_EQ(find("KpOF_layer.3.conv.weight")->shape, (std::vector<int64_t>{24, 256, 1}));
  EXPECT_EQ(find("rgbd_feat.conv3.weight")->shape, (std::vector<int64_t>{512, 256, 1}));
  EXPECT_FALSE(find("cnn.model.feats.fc.weight")->used);
}

TEST(NetworkConfig, JsonRoundTripAndFieldErrors) {
  const NetworkConfig tiny = NetworkConfig::tiny();
  const NetworkConfig back = NetworkConfig::from_json(tiny.to_json());
  EXPECT_EQ(back.to_json(), tiny.to_json());
  nlohmann::json j = tiny.to_json();
  j["pointnet"]["sa"][1].erase("npoint");
  try {
    NetworkConfig::from_json(j);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pointnet.sa[1].npoint"), std::string::npos) << e.what();
  }
  j = tiny.to_json();
  j["height"] = "tall";
  EXPECT_THROW(NetworkConfig::from_json(j), std::invalid_argument);
  j = tiny.to_json();
  j["width"] = 60;
  try {
    NetworkConfig::from_json(j);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("multiples of 8"), std::string::npos) << e.what();
  }
}

TEST(WeightStore, RandomWeightsFitTheSpecsAndMismatchesAreListed) {
  const NetworkConfig c = NetworkConfig::tiny();
  WeightStore w = random_weights(c, 1);
  EXPECT_TRUE(w.mismatches(expected_weights(c)).empty());
  w.put("cnn.model.feats.conv1.weight", {8, 3, 5, 5}, std::vector<float>(8 * 3 * 25));
  w.put("bogus.weight", {2}, {1, 2});
  const auto problems = w.mismatches(expected_weights(c));
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[0].find("cnn.model.feats.conv1.weight is [8, 3, 5, 5], expected [8, 3, 7, 7]"),
            std::string::npos)
      << problems[0];
  EXPECT_NE(problems[1].find("unexpected bogus.weight"), std::string::npos) << problems[1];
}

}  // namespace
}  // namespace pvn3d

namespace pvn3d {
namespace {

std::string config_error(const nlohmann::json& j) {
  try {
    NetworkConfig::from_json(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

// Every size a model file may claim is bounded before anything is allocated for it: a model
// claiming a 65536 x 65536 image made the estimator allocate tens of GB for the sampling order.
TEST(NetworkConfig, SizesBeyondTheLimitsAreRefusedByName) {
  const nlohmann::json tiny = NetworkConfig::tiny().to_json();
  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = tiny;
    edit(j);
    return config_error(j);
  };
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](auto& j) { j["height"] = j["width"] = 65536; },
       "image 65536 x 65536 (width x height) must be 1 to 4096 pixels per side"},
      {[](auto& j) { j["width"] = 4104; }, "image 4104 x 48"},
      {[](auto& j) { j["num_points"] = 49153; }, "num_points = 49153 is more than the 49152"},
      {[](auto& j) { j["num_points"] = 2831; }, "num_points = 2831 must be a multiple of 4"},
      {[](auto& j) { j["num_classes"] = 513; }, "num_classes = 513 is more than the 512"},
      {[](auto& j) { j["num_keypoints"] = 65; }, "num_keypoints = 65 is more than the 64"},
      {[](auto& j) { j["resnet"]["widths"][2] = 16385; }, "resnet.widths[2] = 16385"},
      {[](auto& j) { j["resnet"]["blocks"][0] = 65; }, "resnet.blocks[0] = 65"},
      {[](auto& j) { j["psp"]["pool_sizes"][0] = 65; }, "psp.pool_sizes[0] = 65"},
      {[](auto& j) { j["heads"]["seg"][1] = 100000; }, "heads.seg[1] = 100000 is wider"},
      {[](auto& j) { j["pointnet"]["sa"][0]["scales"][0]["nsample"] = 1025; },
       "pointnet.sa[0].scales[0].nsample = 1025"},
      {[](auto& j) { j["pointnet"]["sa"][0]["scales"][0]["radius"] = 1e300; },
       "pointnet.sa[0].scales[0].radius must be positive and at most 100 m"},
      {[](auto& j) { j["heads"]["kp"] = std::vector<int>(17, 8); }, "has 17 entries"},
      // Integers that do not fit an int were truncated by nlohmann's get<int>.
      {[](auto& j) { j["height"] = 1000000000000; }, "'height' = 1000000000000 is out of range"},
      {[](auto& j) { j["width"] = 64.5; }, "'width' must be an integer, got 64.5"},
      {[](auto& j) { j["fusion"]["conv3"] = -2147483649LL; }, "'fusion.conv3' = -2147483649"},
  };
  for (const auto& [edit, fragment] : cases) {
    const std::string m = with(edit);
    EXPECT_NE(m.find(fragment), std::string::npos) << "expected '" << fragment << "', got " << m;
  }
  // The limits themselves are accepted (an image of 4096 x 4096, 49152 points).
  EXPECT_EQ(with([](auto& j) { j["height"] = j["width"] = 4096; }), "(accepted)");
  EXPECT_EQ(with([](auto& j) { j["num_points"] = 49152; }), "(accepted)");
}

// The point and class limits are the kernels' own: group_by_label takes at most 49152 points and
// 2048 groups (the default multi-instance voting uses classes x 4).
TEST(NetworkConfig, PointAndClassLimitsAreTheKernels) {
  auto group = [](int64_t points, int64_t groups) {
    Graph g;
    kernels::add_group_by_label(g, "g", g.input("labels", i32({points})), groups, 1);
    g.infer_all();
  };
  EXPECT_NO_THROW(group(NetworkLimits::kMaxPoints, NetworkLimits::kMaxClasses * 4));
  EXPECT_THROW(group(NetworkLimits::kMaxPoints + 1, 4), std::exception);
  EXPECT_THROW(group(16, NetworkLimits::kMaxClasses * 4 + 1), std::exception);
}

}  // namespace
}  // namespace pvn3d
