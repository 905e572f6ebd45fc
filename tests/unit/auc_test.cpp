// The VOCap AUC against values computed by hand from the rule in docs/pvn3d-notes.md section 7.2.
#include "host/eval/auc.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace pvn3d {
namespace {

double auc(std::vector<double> d) {
  return vocap_auc(d);
}

TEST(VocapAuc, OneDistanceCountsFullyWhateverItsValueBelowTheCap) {
  // mrec = [0, 0.05, 0.1], mpre = [0, 1, 1]: (0.05 * 1 + 0.05 * 1) * 10 * 100.
  EXPECT_DOUBLE_EQ(auc({0.05}), 100.0);
  // mrec = [0, 0.1, 0.1]: only the first step changes mrec: 0.1 * 1 * 1000.
  EXPECT_DOUBLE_EQ(auc({0.1}), 100.0);
  EXPECT_DOUBLE_EQ(auc({0.0}), 100.0);
}

TEST(VocapAuc, RampGives59Point09) {
  // 0, 0.01, ..., 0.1 (n = 11): steps at 0.01 .. 0.1 with accuracies 2/11 .. 11/11:
  // 0.01 * (2 + ... + 11) / 11 * 1000 = 650 / 11 = 59.0909...
  std::vector<double> d;
  for (int i = 0; i <= 10; ++i)
    d.push_back(i * 0.01);
  EXPECT_NEAR(auc(d), 650.0 / 11.0, 1e-5);
}

TEST(VocapAuc, EmptyOrAllBeyondTheCapGivesZero) {
  EXPECT_EQ(auc({}), 0.0);
  EXPECT_EQ(auc({0.1000001, 0.5, std::numeric_limits<double>::infinity()}), 0.0);
}

TEST(VocapAuc, FailuresCountInN) {
  // [0.02, 0.2]: acc = [0.5, 1]; kept [0.02]; mrec = [0, 0.02, 0.1], mpre = [0, .5, .5]:
  // (0.02 * 0.5 + 0.08 * 0.5) * 1000 = 50.
  EXPECT_NEAR(auc({0.2, 0.02}), 50.0, 1e-9);
  // [0, 0.05, 0.2, 0.3]: mrec = [0, 0, 0.05, 0.1], mpre = [0, .25, .5, .5]:
  // (0.05 * 0.5 + 0.05 * 0.5) * 1000 = 50.
  EXPECT_NEAR(auc({0.3, 0.05, 0.2, 0.0}), 50.0, 1e-9);
}

TEST(VocapAuc, EqualDistancesTakeTheFirstAccuracy) {
  // [0.03, 0.03]: mrec = [0, .03, .03, .1], mpre = [0, .5, 1, 1]; mrec changes at 1 and 3:
  // (0.03 * 0.5 + 0.07 * 1) * 1000 = 85 (the exact area would be 100).
  EXPECT_NEAR(auc({0.03, 0.03}), 85.0, 1e-9);
}

TEST(VocapAuc, AccuracyIsFloat32AsInNumpy) {
  // [0.1, 0.1, 0.1]: 0.1 * float32(1/3) * 1000; float32(1/3) = 0.3333333432674408.
  EXPECT_NEAR(auc({0.1, 0.1, 0.1}), 33.33333432674408, 1e-9);
  EXPECT_GT(std::abs(auc({0.1, 0.1, 0.1}) - 100.0 / 3.0), 5e-7);
}

TEST(VocapAuc, CurveAlwaysClosesAtPointOne) {
  // max_dis 0.2 keeps 0.15, but VOCap appends 0.1: mrec = [0, 0.15, 0.1]:
  // (0.15 * 1 + (0.1 - 0.15) * 1) * 1000 = 100, as the official code computes it.
  EXPECT_NEAR(vocap_auc(std::vector<double>{0.15}, 0.2), 100.0, 1e-9);
  // max_dis 0.05 drops 0.08: [0.02, 0.08] -> kept [0.02] with acc 0.5: (0.02 + 0.08) * .5 * 1000.
  EXPECT_NEAR(vocap_auc(std::vector<double>{0.02, 0.08}, 0.05), 50.0, 1e-9);
}

TEST(VocapAuc, RefusesNegativeOrNaN) {
  EXPECT_THROW(auc({-0.01}), std::invalid_argument);
  EXPECT_THROW(auc({std::numeric_limits<double>::quiet_NaN()}), std::invalid_argument);
}

TEST(PercentBelow, IsStrict) {
  const std::vector<double> d = {0.01, 0.02, 0.019999, 0.5};
  EXPECT_DOUBLE_EQ(percent_below(d, 0.02), 50.0);
  EXPECT_EQ(percent_below(std::vector<double>{}, 0.02), 0.0);
}

// The curve the plots draw: distances 0.03, inf, 0.01, 0.2 (> 0.1: a failure) of n = 4 sort to
// 0.01, 0.03, then two failures; the points are (0, 0), (0.01, 1/4), (0.03, 2/4), (0.1, 2/4), and
// its area (0.01 x 1/4 + 0.02 x 2/4 + 0.07 x 2/4) x 1000 = 47.5 is the AUC.
TEST(VocapCurve, StepsAtTheSortedDistancesWithTheAccuracyAtTheirRightEnd) {
  const std::vector<double> d = {0.03, std::numeric_limits<double>::infinity(), 0.01, 0.2};
  const VocapCurve c = vocap_curve(d);
  EXPECT_EQ(c.recall, (std::vector<double>{0.0, 0.01, 0.03, 0.1}));
  EXPECT_EQ(c.accuracy, (std::vector<double>{0.0, 0.25, 0.5, 0.5}));
  EXPECT_NEAR(vocap_area(c), 47.5, 1e-9);
  EXPECT_NEAR(vocap_auc(d), 47.5, 1e-9);
  EXPECT_TRUE(vocap_curve(std::vector<double>{0.5}).recall.empty());
}

}  // namespace
}  // namespace pvn3d
