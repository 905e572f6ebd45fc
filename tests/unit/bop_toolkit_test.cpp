// Our BOP19 metrics against the official BOP toolkit's own output (tests/data/bop_toolkit,
// recorded by tools/bop_toolkit_compare.py): the same pvn3d synth dataset, regenerated here from
// its seed, the same results CSV, and per estimate the toolkit's VSD / MSSD / MSPD and its average
// recalls. Tolerances (docs/evaluation.md): MSSD and MSPD are the same arithmetic on the same
// points (1e-6 relative); VSD renders with OpenGL there and with our rasteriser here, which
// differ at pixels whose centre lies on a triangle edge (0.01 per estimate and tau; measured
// 0.0022); the average recalls 0.002 (measured 0).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <tuple>

#include "host/eval/csv_predictor.h"
#include "host/eval/evaluator.h"
#include "host/io/json_fields.h"
#include "host/synth/generator.h"
#include "tests/support/golden.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

constexpr double kTolMssdMspdRel = 1e-6;
constexpr double kTolVsd = 0.01;
constexpr double kTolAr = 0.002;

// `pvn3d synth --out DIR --frames 20 --frames-per-scene 10 --width 160 --height 120 --seed 11`.
void make_dataset(const std::string& dir) {
  synth::SynthOptions o;
  o.out_dir = dir;
  o.frames = 20;
  o.frames_per_scene = 10;
  o.seed = 11;
  o.camera = synth::ycb_k1_camera(160, 120);
  o.objects = synth::resolve_objects("default", {});
  o.threads = 2;
  synth::generate_dataset(o);
}

nlohmann::json data(const char* file) {
  return read_json_file((test::test_data_dir("bop_toolkit") / file).string());
}

// The evaluation of the recorded CSV on the regenerated dataset, made once per process (inside a
// test, so that a failure to make it fails the test).
const EvalReport& report() {
  static std::unique_ptr<test::TempDir> dir;  // removed when the process ends
  static std::unique_ptr<EvalReport> r;
  if (!r) {
    dir = std::make_unique<test::TempDir>();
    make_dataset(dir->path().string());
    const auto d = bop::Dataset::open(dir->path().string(), "test");
    CsvPredictor csv((test::test_data_dir("bop_toolkit") / "pvn3dvk_synth-test.csv").string(), d);
    r = std::make_unique<EvalReport>(evaluate(d, csv, {}));
  }
  return *r;
}

TEST(BopToolkit, PerEstimateErrorsMatchTheToolkits) {
  const EvalReport* report_ = nullptr;
  ASSERT_NO_THROW(report_ = &report());
  ASSERT_TRUE(report_->has_bop19) << report_->bop19_missing;
  std::map<std::tuple<int, int, int, int>, const bop19::Estimate*> ours;
  for (const auto& f : report_->frame_results)
    for (const auto& t : f.bop19.targets)
      for (const auto& e : t.estimates)
        ours[{f.bop19.scene_id, f.bop19.im_id, t.obj_id, e.est_id}] = &e;
  const nlohmann::json theirs = data("toolkit_errors.json");
  ASSERT_EQ(ours.size(), theirs.size());
  double worst_vsd = 0;
  size_t compared = 0;
  for (const auto& t : theirs) {
    const auto key = std::make_tuple(t["scene_id"].get<int>(), t["im_id"].get<int>(),
                                     t["obj_id"].get<int>(), t["est_id"].get<int>());
    ASSERT_TRUE(ours.count(key)) << t.dump();
    const bop19::Estimate& e = *ours.at(key);
    EXPECT_EQ(e.score, t["score"].get<double>());
    ASSERT_EQ(e.errors.size(), t["errors"].size()) << t.dump();
    for (const auto& g : e.errors) {
      const nlohmann::json& te = t["errors"].at(std::to_string(g.gt_index));
      if (te["mssd"].is_null()) {
        EXPECT_TRUE(std::isinf(g.mssd));
      } else {
        EXPECT_NEAR(g.mssd, te["mssd"].get<double>(), kTolMssdMspdRel * te["mssd"].get<double>());
      }
      EXPECT_NEAR(g.mspd, te["mspd"].get<double>(), kTolMssdMspdRel * te["mspd"].get<double>());
      ASSERT_EQ(g.vsd.size(), te["vsd"].size());
      for (size_t k = 0; k < g.vsd.size(); ++k) {
        EXPECT_NEAR(g.vsd[k], te["vsd"][k].get<double>(), kTolVsd) << t.dump();
        worst_vsd = std::max(worst_vsd, std::abs(g.vsd[k] - te["vsd"][k].get<double>()));
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 70u);
  std::printf("BopToolkit: %zu estimate-instance pairs, max |VSD - toolkit's| %.5f\n", compared,
              worst_vsd);
}

TEST(BopToolkit, AverageRecallsMatchTheToolkits) {
  const EvalReport* report_ = nullptr;
  ASSERT_NO_THROW(report_ = &report());
  const nlohmann::json s = data("toolkit_scores.json");
  const bop19::Scores& b = report_->bop19;
  EXPECT_NEAR(b.ar, s["ar"].get<double>(), kTolAr);
  EXPECT_NEAR(b.ar_vsd, s["ar_vsd"].get<double>(), kTolAr);
  EXPECT_NEAR(b.ar_mssd, s["ar_mssd"].get<double>(), kTolAr);
  EXPECT_NEAR(b.ar_mspd, s["ar_mspd"].get<double>(), kTolAr);
  EXPECT_EQ(b.targets, s["targets"].get<size_t>());
  // The recall at every threshold, in the toolkit's order.
  for (const char* kind : {"vsd", "mssd", "mspd"}) {
    const auto& mine = std::string(kind) == "vsd"    ? b.recall_vsd
                       : std::string(kind) == "mssd" ? b.recall_mssd
                                                     : b.recall_mspd;
    const auto theirs = s[std::string("recall_") + kind].get<std::vector<double>>();
    ASSERT_EQ(mine.size(), theirs.size()) << kind;
    for (size_t k = 0; k < mine.size(); ++k)
      EXPECT_NEAR(mine[k], theirs[k], kTolAr) << kind << " threshold " << k;
  }
  ASSERT_EQ(b.objects.size(), s["objects"].size());
  for (const auto& o : b.objects) {
    const nlohmann::json& t = s["objects"].at(std::to_string(o.obj_id));
    EXPECT_NEAR(o.ar, t["ar"].get<double>(), kTolAr) << o.obj_id;
    EXPECT_NEAR(o.ar_vsd, t["ar_vsd"].get<double>(), kTolAr) << o.obj_id;
    EXPECT_NEAR(o.ar_mssd, t["ar_mssd"].get<double>(), kTolAr) << o.obj_id;
    EXPECT_NEAR(o.ar_mspd, t["ar_mspd"].get<double>(), kTolAr) << o.obj_id;
  }
}

}  // namespace
}  // namespace pvn3d
