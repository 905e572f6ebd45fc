#include "host/network_config.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "host/weights.h"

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
