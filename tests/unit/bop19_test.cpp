// The BOP19 metrics on cases computed by hand: symmetry sets, MSSD and MSPD of known offsets,
// VSD of a plate moved back, the greedy matching with its validity and top-k rules, and the
// pose confidence that orders the estimates.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "host/eval/bop19.h"
#include "host/eval/vsd.h"
#include "host/synth/shapes.h"

namespace pvn3d::bop19 {
namespace {

TEST(Bop19, ThresholdsAreTheToolkits) {
  const auto f = fraction_thresholds();
  ASSERT_EQ(f.size(), 10u);
  EXPECT_EQ(f[0], 0.05);
  EXPECT_EQ(f[2], 0.05 + 2 * 0.05);  // 0.15000000000000002, not 0.15
  EXPECT_NE(f[2], 0.15);
  EXPECT_EQ(f[9], 0.05 + 9 * 0.05);
  EXPECT_EQ(mspd_thresholds(), (std::vector<double>{5, 10, 15, 20, 25, 30, 35, 40, 45, 50}));
}

TEST(Bop19, SymmetrySetsComposeDiscreteAndContinuous) {
  bop::ObjectInfo none;
  EXPECT_EQ(symmetry_transformations(none).size(), 1u);
  bop::ObjectInfo cont;
  cont.symmetries_continuous.push_back({});
  const auto c = symmetry_transformations(cont);
  ASSERT_EQ(c.size(), 315u);  // ceil(pi / 0.01)
  EXPECT_TRUE(c[0].R.isIdentity(1e-15));
  EXPECT_NEAR(Eigen::AngleAxisd(c[1].R).angle(), 2 * M_PI / 315, 1e-12);
  bop::ObjectInfo both = cont;
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = flip(2, 2) = -1;
  flip(0, 3) = 5;  // a translation in mm, carried through the composition
  both.symmetries_discrete.push_back(flip);
  const auto b = symmetry_transformations(both);
  ASSERT_EQ(b.size(), 630u);
  EXPECT_TRUE(b[315].R.isApprox(flip.topLeftCorner<3, 3>()));
  EXPECT_TRUE(b[315].t_mm.isApprox(Eigen::Vector3d(5, 0, 0)));
  // R_cont(k) * flip, t = R_cont(k) * (5, 0, 0).
  EXPECT_TRUE(b[316].t_mm.isApprox(c[1].R * Eigen::Vector3d(5, 0, 0)));
}

TEST(Bop19, MssdAndMspdOfKnownOffsets) {
  const std::vector<Eigen::Vector3d> pts = {{-50, 0, 0}, {50, 0, 0}, {0, 20, 0}, {0, 0, 30}};
  const std::vector<SymmetryTransform> id(1);
  const PoseMm gt{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1000)};
  PoseMm est = gt;
  est.t.x() += 10;
  EXPECT_NEAR(mssd(est, gt, pts, id), 10.0, 1e-12);
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  // u = 500 x / z + 320: 10 mm at z = 1000 is 5 px; the point at z = 1030 moves 500 * 10 / 1030.
  EXPECT_NEAR(mspd(est, gt, K, pts, id), 5.0, 1e-9);
  // A 90-degree turn about z: the far points (50 mm from the axis) move 50 sqrt(2) mm.
  est = gt;
  est.R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(mssd(est, gt, pts, id), 50 * std::sqrt(2.0), 1e-9);
  // ... and nothing once the turn is a symmetry.
  std::vector<SymmetryTransform> quarter = id;
  quarter.push_back({est.R, Eigen::Vector3d::Zero()});
  EXPECT_NEAR(mssd(est, gt, pts, quarter), 0.0, 1e-9);
}

TEST(Bop19, VsdOfAPlateMovedBack) {
  // A 100 x 100 mm plate facing the camera at 500 mm, the test depth exactly its render. The
  // estimate 60 mm further back covers (500 / 560)^2 of the ground truth's silhouette, all inside
  // it: for tau below 60 / diameter every union pixel costs 1; above, only the ring does.
  Mesh plate = synth::make_plane(100.f, 100.f, 10.f);
  const VsdRenderer ren(plate);
  Eigen::Matrix3d K;
  K << 400, 0, 160, 0, 400, 120, 0, 0, 1;
  const PoseMm gt{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 500)};
  const PoseMm est{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 560)};
  const auto dg = ren.render(gt, K, 320, 240), de = ren.render(est, K, 320, 240);
  DepthMm test{320, 240, dg};
  const double diameter = 100 * std::sqrt(2.0);  // 60 / 141.4 = 0.42
  const auto e = vsd(test, de, dg, K, kVsdDeltaMm, vsd_taus(), diameter);
  ASSERT_EQ(e.size(), 10u);
  for (size_t k = 0; k < 8; ++k)  // tau 0.05 .. 0.40
    EXPECT_NEAR(e[k], 1.0, 1e-12) << k;
  const double ring = 1 - (500.0 / 560.0) * (500.0 / 560.0);
  EXPECT_NEAR(e[9], ring, 0.02);  // tau 0.5: the off-axis pixels are < 60 / cos further
  // The same pose scores 0 at every tau; poses whose spheres do not overlap are skipped as 1.
  for (double v : vsd(test, dg, dg, K, kVsdDeltaMm, vsd_taus(), diameter))
    EXPECT_EQ(v, 0.0);
  EXPECT_TRUE(sphere_projections_overlap(70, gt.t, est.t));
  EXPECT_FALSE(sphere_projections_overlap(70, gt.t, Eigen::Vector3d(400, 0, 500)));
}

// Two instances of object 7 (gt 0 valid, gt 1 not) and three estimates, best first.
FrameRecord two_instances() {
  FrameRecord f;
  f.width = 640;
  Target t;
  t.obj_id = 7;
  t.inst_count = 1;
  t.valid_gt = {0};
  auto est = [](int id, double score, double e0, double e1) {
    Estimate e;
    e.est_id = id;
    e.score = score;
    e.errors = {{0, std::vector<double>(10, e0), e0 * 100, e0 * 100},
                {1, std::vector<double>(10, e1), e1 * 100, e1 * 100}};
    return e;
  };
  // The first estimate sits on the invalid instance (error 0.01) and 0.27 from the valid one;
  // the second 0.12 from the valid one.
  t.estimates = {est(0, 0.9, 0.27, 0.01), est(1, 0.5, 0.12, 0.9)};
  f.targets.push_back(t);
  return f;
}

TEST(Bop19, MatchingTakesOnlyValidInstancesInScoreOrder) {
  const Scores s = score({two_instances()}, {{7, 100.0}});
  EXPECT_EQ(s.targets, 1u);
  // Thresholds 0.05 .. 0.5: the first estimate matches the valid instance above 0.27 (thresholds
  // 0.3 .. 0.5), else the second one does above 0.12 (0.15 .. 0.25); below, nothing.
  // MSSD errors are 100 x e mm over a 100 mm diameter: the same fractions.
  const std::vector<double> want = {0, 0, 1, 1, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(s.recall_mssd, want);
  EXPECT_NEAR(s.ar_mssd, 0.8, 1e-12);
  // VSD: the same errors at every tau.
  for (size_t tau = 0; tau < 10; ++tau)
    for (size_t th = 0; th < 10; ++th)
      EXPECT_EQ(s.recall_vsd[tau * 10 + th], want[th]);
  // MSPD: 100 x e px against 5 .. 50 px (x 640 / 640): 27 px below 30 .. 50, 12 px below 15 ...
  EXPECT_EQ(s.recall_mspd, (std::vector<double>{0, 0, 1, 1, 1, 1, 1, 1, 1, 1}));
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_NEAR(s.objects[0].ar, 0.8, 1e-12);
  // An image half as wide doubles the pixel errors: 24 px only below 25 .. 50.
  FrameRecord narrow = two_instances();
  narrow.width = 320;
  EXPECT_EQ(score({narrow}, {{7, 100.0}}).recall_mspd,
            (std::vector<double>{0, 0, 0, 0, 1, 1, 1, 1, 1, 1}));
  EXPECT_THROW(score({two_instances()}, {}), std::invalid_argument);
}

TEST(Bop19, TestTargetFilesAreReadAndBadOnesNamed) {
  const auto path = std::filesystem::temp_directory_path() / "pvn3d_bop19_targets.json";
  auto write = [&](const std::string& text) {
    std::ofstream(path) << text;
    return path.string();
  };
  const auto t = read_test_targets(
      write("[{\"scene_id\": 48, \"im_id\": 1, \"obj_id\": 2, \"inst_count\": 3}]"));
  EXPECT_EQ(t.at({48, 1}).at(2), 3);
  auto refusal = [&](const std::string& text) {
    try {
      read_test_targets(write(text));
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("{}").find("expected a list"), std::string::npos);
  EXPECT_NE(refusal("[{\"scene_id\": 1, \"im_id\": 1, \"obj_id\": 2}]").find("inst_count"),
            std::string::npos);
  EXPECT_NE(refusal("[{\"scene_id\": 1, \"im_id\": 1, \"obj_id\": 2, \"inst_count\": 0}]")
                .find("inst_count"),
            std::string::npos);
  const std::string one = "{\"scene_id\": 1, \"im_id\": 1, \"obj_id\": 2, \"inst_count\": 1}";
  EXPECT_NE(refusal("[" + one + ", " + one + "]").find("listed twice"), std::string::npos);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace pvn3d::bop19
