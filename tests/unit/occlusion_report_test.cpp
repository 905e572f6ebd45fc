// The accuracy by occlusion (host/eval/occlusion_report.h) on a dataset whose visib_fract values
// and pose errors are chosen, against bins, shares and AUCs computed by hand.
#include "host/eval/occlusion_report.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "host/eval/evaluator.h"
#include "host/io/json_fields.h"
#include "host/mesh/mesh.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

namespace fs = std::filesystem;

TEST(OcclusionBin, TenPercentBinsWithEdgesInTheUpperBin) {
  EXPECT_EQ(occlusion_bin(1.0), 0);   // fully visible
  EXPECT_EQ(occlusion_bin(0.95), 0);  // 5 % hidden
  EXPECT_EQ(occlusion_bin(0.9), 1);   // 10 % hidden: the upper bin, though 1 - 0.9 < 0.1
  EXPECT_EQ(occlusion_bin(0.35), 6);  // 65 %
  EXPECT_EQ(occlusion_bin(0.1), 9);   // 90 %
  EXPECT_EQ(occlusion_bin(0.0), 9);   // 100 % hidden: the last bin is closed
}

// One object (a tetrahedron of 100 mm legs: for a shift below 50 mm every shifted vertex is
// nearest to itself, so ADD-S is the shift), six instances 300 mm apart with chosen visib_fract.
struct Instance {
  double visib_fract;
  double shift_m;  // the prediction's error along x; < 0: no prediction
};
const Instance kInstances[] = {
    {0.95, 0.005},  // bin 0
    {0.90, 0.030},  // bin 1 (edge)
    {0.85, 0.005},  // bin 1
    {0.55, -1},     // bin 4, missed
    {0.00, 0.010},  // bin 9
    {0.02, 0.025},  // bin 9
};

void write_dataset(const fs::path& root) {
  fs::create_directories(root / "models");
  fs::create_directories(root / "test" / "000000");
  Mesh m;
  m.positions = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {0, 0, 100}};  // mm
  m.triangles = {{0, 1, 2}};
  write_ply((root / "models" / "obj_000001.ply").string(), m, {});
  write_json_file((root / "models" / "models_info.json").string(),
                  nlohmann::json::parse(R"({"1": {"diameter": 141.42}})"));
  write_json_file((root / "test" / "000000" / "scene_camera.json").string(),
                  nlohmann::json::parse(R"({"0": {"cam_K": [500, 0, 32, 0, 500, 24, 0, 0, 1]}})"));
  nlohmann::json gt = nlohmann::json::array(), info = nlohmann::json::array();
  int k = 0;
  for (const Instance& i : kInstances) {
    gt.push_back({{"obj_id", 1},
                  {"cam_R_m2c", {1, 0, 0, 0, 1, 0, 0, 0, 1}},
                  {"cam_t_m2c", {300 * k++, 0, 800}}});
    info.push_back({{"bbox_obj", {0, 0, 1, 1}},
                    {"bbox_visib", {0, 0, 1, 1}},
                    {"px_count_all", 100},
                    {"px_count_valid", 100},
                    {"px_count_visib", 100},
                    {"visib_fract", i.visib_fract}});
  }
  write_json_file((root / "test" / "000000" / "scene_gt.json").string(), {{"0", gt}});
  write_json_file((root / "test" / "000000" / "scene_gt_info.json").string(), {{"0", info}});
}

class Shifted final : public PosePredictor {
 public:
  std::string name() const override { return "shifted"; }
  bool needs_images() const override { return false; }
  std::vector<PosePrediction> predict(const FrameInput&) override {
    std::vector<PosePrediction> out;
    int k = 0;
    for (const Instance& i : kInstances) {
      const double x = 0.3 * k++;
      if (i.shift_m >= 0)
        out.push_back({1, Eigen::Matrix3d::Identity(), {x + i.shift_m, 0.0, 0.8}, 1.0 - 0.1 * k});
    }
    return out;
  }
};

TEST(OcclusionReport, BinsTheInstancesByTheirInvisibleShare) {
  test::TempDir dir;
  write_dataset(dir.path());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  Shifted predictor;
  EvalOptions o;
  o.bop19 = false;
  const EvalReport r = evaluate(d, predictor, o);
  ASSERT_EQ(r.instances.size(), 6u);
  for (size_t k = 0; k < 6; ++k)
    EXPECT_EQ(r.instances[k].visib_fract, kInstances[k].visib_fract) << k;
  const OcclusionReport occ = occlusion_report(r.instances, o);
  ASSERT_TRUE(occ.available);
  EXPECT_EQ(occ.without_visib, 0u);
  // By hand: bin 0 holds 5 mm (below 2 cm; one distance: AUC 100); bin 1 holds 30 and 5 mm
  // (50 %; AUC (0.005 x 1/2 + 0.025 + 0.07) x 1000 = 97.5); bin 4 the missed one (0 %, AUC 0);
  // bin 9 holds 10 and 25 mm (50 %; (0.01 x 1/2 + 0.015 + 0.075) x 1000 = 95).
  const size_t want_n[kOcclusionBins] = {1, 2, 0, 0, 1, 0, 0, 0, 0, 2};
  const double want_below[kOcclusionBins] = {100, 50, 0, 0, 0, 0, 0, 0, 0, 50};
  const double want_auc[kOcclusionBins] = {100, 97.5, 0, 0, 0, 0, 0, 0, 0, 95};
  for (int b = 0; b < kOcclusionBins; ++b) {
    const OcclusionBin& bin = occ.bins[static_cast<size_t>(b)];
    EXPECT_EQ(bin.instances, want_n[b]) << "bin " << b;
    EXPECT_NEAR(bin.adds_below, want_below[b], 1e-9) << "bin " << b;
    EXPECT_NEAR(bin.adds_auc, want_auc[b], 1e-4) << "bin " << b;  // float32 accuracies
    EXPECT_NEAR(bin.invisible_min, 0.1 * b, 1e-12);
    EXPECT_NEAR(bin.invisible_max, 0.1 * (b + 1), 1e-12);
  }
  const nlohmann::json j = occlusion_json(occ);
  EXPECT_EQ(j.at("bins").size(), 10u);
  EXPECT_EQ(j.at("bins").at(9).at("instances"), 2);
  const std::string table = occlusion_table(occ, o);
  EXPECT_NE(table.find("90-100 %"), std::string::npos) << table;
  EXPECT_NE(table.find("97.50"), std::string::npos) << table;
}

TEST(OcclusionReport, WithoutVisibFractSaysSo) {
  InstanceResult i;  // visib_fract NaN
  i.adds = 0.001;
  const OcclusionReport occ = occlusion_report({i, i}, EvalOptions{});
  EXPECT_FALSE(occ.available);
  EXPECT_EQ(occ.without_visib, 2u);
  EXPECT_NE(occlusion_table(occ, EvalOptions{}).find("no visib_fract"), std::string::npos);
}

}  // namespace
}  // namespace pvn3d
