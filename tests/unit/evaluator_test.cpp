// The evaluator end to end on datasets with known answers: the ground truth scores 100, a known
// translation error gives the AUC computed by hand, missing poses count as failures, and
// several instances of one object are matched greedily by score.
#include "host/eval/evaluator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "host/eval/confusion.h"
#include "host/eval/results_writer.h"
#include "host/io/json_fields.h"
#include "host/mesh/mesh.h"
#include "tests/support/mini_dataset.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

namespace fs = std::filesystem;

// Predictions made by a function of the frame's ground truth.
class FnPredictor final : public PosePredictor {
 public:
  using Fn = std::function<std::vector<PosePrediction>(const bop::Frame&)>;
  FnPredictor(const bop::Dataset& d, Fn fn) : fn_(std::move(fn)) {
    for (const auto& s : d.scenes())
      for (const auto& f : s.frames)
        frames_[{f.scene_id, f.im_id}] = &f;
  }
  std::string name() const override { return "test"; }
  bool needs_images() const override { return true; }  // exercises the image loading path
  std::vector<PosePrediction> predict(const FrameInput& in) override {
    EXPECT_GT(in.rgb.width, 0);
    EXPECT_EQ(in.depth_m.size(), static_cast<size_t>(in.rgb.width) * in.rgb.height);
    return fn_(*frames_.at({in.scene_id, in.im_id}));
  }

 private:
  Fn fn_;
  std::map<std::pair<int, int>, const bop::Frame*> frames_;
};

PosePrediction gt_pose(const bop::GtInstance& g, double score = 1) {
  return {g.obj_id, g.R_m2c, g.t_m2c_mm / 1000.0, score};
}

TEST(Evaluator, GroundTruthScoresOneHundredEverywhere) {
  test::TempDir dir;
  const auto summary = test::make_mini_dataset(dir.path().string());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  GtPredictor gt(d);
  EvalOptions o;
  size_t calls = 0;
  const EvalReport r = evaluate(d, gt, o, [&](size_t, size_t total) {
    ++calls;
    EXPECT_EQ(total, 3u);
  });
  EXPECT_EQ(calls, 3u);
  EXPECT_EQ(r.frames, 3u);
  EXPECT_EQ(r.instances.size(), summary.instances);
  for (const auto* m : {&r.all, &r.mean}) {
    EXPECT_EQ(m->add_auc, 100.0);
    EXPECT_EQ(m->adds_auc, 100.0);
    EXPECT_EQ(m->add_s_auc, 100.0);
    EXPECT_EQ(m->adds_below, 100.0);
    EXPECT_EQ(m->add_s_d, 100.0);
  }
  for (const auto& c : r.classes)
    EXPECT_EQ(c.add_s_auc, 100.0) << "class " << c.obj_id;
}

TEST(Evaluator, KnownTranslationErrorGivesTheHandComputedAuc) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  // Every pose 15 mm off along x: ADD = 0.015 for every instance, so with n instances the AUC is
  // (0.015 / n + (0.1 - 0.015)) * 1000 = 15 / n + 85 (the first step takes accuracy 1/n).
  FnPredictor shifted(d, [](const bop::Frame& f) {
    std::vector<PosePrediction> out;
    for (const auto& g : f.gt) {
      out.push_back(gt_pose(g));
      out.back().t.x() += 0.015;
    }
    return out;
  });
  const EvalReport r = evaluate(d, shifted, {});
  const double n = static_cast<double>(r.all.instances);
  EXPECT_NEAR(r.all.add_auc, 15.0 / n + 85.0, 1e-6);
  EXPECT_EQ(r.all.adds_below, 100.0);  // ADD-S <= ADD = 1.5 cm < 2 cm
  for (const auto& c : r.classes) {
    EXPECT_NEAR(c.add_auc, 15.0 / c.instances + 85.0, 1e-6) << "class " << c.obj_id;
    // ADD < 0.1 d exactly for the objects wider than 15 cm.
    const double d_m = d.objects().at(c.obj_id).diameter_mm / 1000.0;
    EXPECT_EQ(c.add_d, 0.015 < 0.1 * d_m ? 100.0 : 0.0) << "class " << c.obj_id;
    EXPECT_LE(c.adds_auc, 100.0);
    EXPECT_GE(c.adds_auc, c.add_auc);
  }
  for (const auto& i : r.instances) {
    EXPECT_TRUE(i.matched);
    EXPECT_NEAR(i.add, 0.015, 1e-12);
  }
}

TEST(Evaluator, MissingPredictionsAreFailures) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  FnPredictor no_box(d, [](const bop::Frame& f) {
    std::vector<PosePrediction> out;
    for (const auto& g : f.gt)
      if (g.obj_id != 1) out.push_back(gt_pose(g));
    return out;
  });
  const EvalReport r = evaluate(d, no_box, {});
  size_t boxes = 0;
  for (const auto& i : r.instances)
    boxes += i.obj_id == 1;
  ASSERT_GT(boxes, 0u) << "the mini dataset should contain the box";
  // ALL: m = n - boxes zeros, then infinities: one step 0 -> 0.1 with accuracy m / n.
  const double n = static_cast<double>(r.all.instances);
  EXPECT_NEAR(r.all.add_auc, 100.0 * (n - boxes) / n, 1e-4);
  EXPECT_NEAR(r.all.adds_below, 100.0 * (n - boxes) / n, 1e-9);
  EXPECT_EQ(r.classes[0].obj_id, 1);
  EXPECT_EQ(r.classes[0].add_auc, 0.0);
  EXPECT_EQ(r.classes[0].add_d, 0.0);
  // MEAN: the mean of the per-class AUCs (0 for the box, 100 for the others).
  const double k = static_cast<double>(r.classes.size());
  EXPECT_NEAR(r.mean.add_s_auc, 100.0 * (k - 1) / k, 1e-9);
}

// Two instances of object 1 in one frame, a 4-point model, predictions in the "wrong" order.
void write_two_instance_dataset(const fs::path& root) {
  fs::create_directories(root / "models");
  fs::create_directories(root / "test" / "000000");
  Mesh m;
  m.positions = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {0, 0, 100}};  // mm
  m.triangles = {{0, 1, 2}};
  write_ply((root / "models" / "obj_000001.ply").string(), m, {});
  write_json_file((root / "models" / "models_info.json").string(),
                  nlohmann::json::parse(R"({"1": {"diameter": 141.42}, "2": {"diameter": 50}})"));
  write_json_file((root / "test" / "000000" / "scene_camera.json").string(),
                  nlohmann::json::parse(R"({"0": {"cam_K": [500, 0, 32, 0, 500, 24, 0, 0, 1]}})"));
  write_json_file((root / "test" / "000000" / "scene_gt.json").string(),
                  nlohmann::json::parse(R"({"0": [
      {"obj_id": 1, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 800]},
      {"obj_id": 1, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [300, 0, 800]}]})"));
}

TEST(Evaluator, InstancesOfOneObjectAreMatchedGreedilyByScore) {
  test::TempDir dir;
  write_two_instance_dataset(dir.path());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  class Fixed final : public PosePredictor {
   public:
    std::string name() const override { return "fixed"; }
    bool needs_images() const override { return false; }
    std::vector<PosePrediction> predict(const FrameInput&) override {
      const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
      // The best-scored pose is 5 mm from instance 1, the next 19 mm from instance 0, and an
      // object that is not in the frame is ignored.
      return {{1, I, {0.0, 0.019, 0.8}, 0.5},
              {1, I, {0.305, 0.0, 0.8}, 0.9},
              {2, I, {0.0, 0.0, 0.5}, 1.0}};
    }
  } fixed;
  const EvalReport r = evaluate(d, fixed, {});
  ASSERT_EQ(r.instances.size(), 2u);
  EXPECT_EQ(r.instances[0].gt_index, 0);
  EXPECT_NEAR(r.instances[0].add, 0.019, 1e-12);
  EXPECT_NEAR(r.instances[1].add, 0.005, 1e-12);
  // ADD(S) AUC of [0.005, 0.019]: (0.005 * 0.5 + 0.014 * 1 + 0.081 * 1) * 1000 = 97.5.
  EXPECT_NEAR(r.all.add_s_auc, 97.5, 1e-9);
  // 0.1 d = 14.142 mm: only the 5 mm one passes.
  EXPECT_EQ(r.all.add_d, 50.0);
  EXPECT_EQ(r.all.adds_below, 100.0);

  // The CSV has one line per prediction, t in millimetres, the frame's time on every row.
  const std::string csv = (dir.path() / "r.csv").string();
  write_bop_csv(csv, r);
  std::ifstream in(csv);
  std::string header, line1, line2, line3;
  std::getline(in, header);
  std::getline(in, line1);
  std::getline(in, line2);
  std::getline(in, line3);
  EXPECT_EQ(header, "scene_id,im_id,obj_id,score,R,t,time");
  EXPECT_EQ(line1.rfind("0,0,1,0.5,1 0 0 0 1 0 0 0 1,0 19 800,", 0), 0u) << line1;
  EXPECT_EQ(line3.rfind("0,0,2,1,", 0), 0u) << line3;
  EXPECT_EQ(line1.substr(line1.rfind(',')), line3.substr(line3.rfind(',')));
}

TEST(Evaluator, SymmetricClassesUseAddS) {
  test::TempDir dir;
  write_two_instance_dataset(dir.path());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  class Rotated final : public PosePredictor {
   public:
    std::string name() const override { return "rotated"; }
    bool needs_images() const override { return false; }
    std::vector<PosePrediction> predict(const FrameInput&) override {
      // R = [[0, 1, 0], [1, 0, 0], [0, 0, -1]] (a rotation: det +1) swaps the model points
      // (100, 0, 0) and (0, 100, 0) and sends (0, 0, 100) to (0, 0, -100).
      Eigen::Matrix3d R;
      R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
      return {{1, R, {0, 0, 0.8}, 1}, {1, Eigen::Matrix3d::Identity(), {0.3, 0, 0.8}, 1}};
    }
  } rotated;
  EvalOptions o;
  const EvalReport plain = evaluate(d, rotated, o);
  o.symmetric_obj_ids = {1};
  const EvalReport sym = evaluate(d, rotated, o);
  // Instance 0: (0,0,0) and (0,0,100) -> (0,0,-100): ADD = (0 + 141.42 + 141.42 + 200) / 4 mm;
  // ADD-S: (0,0,100) -> nearest of {0, (0,100,0), (100,0,0), (0,0,-100)} is 0 at 100 mm: 25 mm.
  const double add0 = (0 + 2 * std::sqrt(2.0) * 0.1 + 0.2) / 4;
  EXPECT_NEAR(plain.instances[0].add, add0, 1e-12);
  EXPECT_NEAR(plain.instances[0].adds, 0.025, 1e-12);
  EXPECT_NEAR(plain.instances[0].add_s, add0, 1e-12);
  EXPECT_NEAR(sym.instances[0].add_s, 0.025, 1e-12);
}

// A look-alike mistaken: every instance of the smallest object id predicted as the next id at its
// true pose counts as confused; the same wrong class 1 m away does not.
TEST(Evaluator, ConfusionsCountAnotherClassAtAnInstancesPlace) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  ASSERT_GE(d.objects().size(), 2u);
  const int a = d.objects().begin()->first, b = std::next(d.objects().begin())->first;
  size_t a_instances = 0;
  for (const auto& s : d.scenes())
    for (const auto& f : s.frames)
      for (const auto& g : f.gt)
        a_instances += g.obj_id == a;
  ASSERT_GT(a_instances, 0u);
  for (const double offset : {0.0, 1.0}) {
    FnPredictor swapped(d, [&](const bop::Frame& f) {
      std::vector<PosePrediction> out;
      for (const auto& g : f.gt) {
        out.push_back(gt_pose(g));
        if (g.obj_id == a) {
          out.back().obj_id = b;
          out.back().t.z() += offset;
        }
      }
      return out;
    });
    const EvalReport r = evaluate(d, swapped, {});
    const auto c = count_confusions(d, r.predictions);
    if (offset > 0) {
      EXPECT_TRUE(c.empty());
      continue;
    }
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0].gt_obj_id, a);
    EXPECT_EQ(c[0].predicted_obj_id, b);
    EXPECT_EQ(c[0].instances, a_instances);
    EXPECT_EQ(c[0].confused, a_instances);
    EXPECT_EQ(c[0].rate(), 100.0);
    const std::string table = confusions_table(c, {}, 0.25);
    EXPECT_NE(table.find(std::to_string(a) + " -> " + std::to_string(b)), std::string::npos)
        << table;
    EXPECT_EQ(confusions_json(c)[0]["confused"], a_instances);
  }
  EXPECT_NE(confusions_table({}, {}, 0.25).find("none"), std::string::npos);
}

}  // namespace
}  // namespace pvn3d
