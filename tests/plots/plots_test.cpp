// The charts of `pvn3d eval --plot` (host/cli/plots.h, eval_plots.h), checked on their pixels:
// the frame is where the layout says, a curve's pixel at a known threshold is at the height
// computed here by hand from the frame, bars fill what they should, and the legend shows every
// series' colour. OpenCV is the CLI's dependency, so this binary links it (the unit binary does
// not).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/cli/eval_plots.h"
#include "host/cli/plots.h"

namespace pvn3d::cli {
namespace {

bool has_colour(const cv::Mat& img, int row, int col, const cv::Scalar& c) {
  const cv::Vec3b p = img.at<cv::Vec3b>(row, col);
  return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

// The rows of column `col` strictly inside the frame that have colour c.
std::vector<int> rows_with(const cv::Mat& img, const cv::Rect& frame, int col, cv::Scalar c) {
  std::vector<int> rows;
  for (int r = frame.y + 1; r < frame.y + frame.height - 1; ++r)
    if (has_colour(img, r, col, c)) rows.push_back(r);
  return rows;
}

// The pixel of data (x, y), computed here from the frame: x.min at the left column, x.max at the
// right one, y.min at the bottom row, y.max at the top one, linear between.
int column_of(const cv::Rect& f, const Axis& a, double x) {
  return f.x + static_cast<int>(std::lround((x - a.min) / (a.max - a.min) * (f.width - 1)));
}
int row_of(const cv::Rect& f, const Axis& a, double y) {
  return f.y + f.height - 1 -
         static_cast<int>(std::lround((y - a.min) / (a.max - a.min) * (f.height - 1)));
}

// The frame is black where plot_area says: its four corners and the middle of each side.
void expect_frame(const cv::Mat& img, const cv::Rect& f) {
  const cv::Scalar black(0, 0, 0);
  const int r = f.x + f.width - 1, b = f.y + f.height - 1;
  for (const cv::Point p :
       {cv::Point(f.x, f.y), cv::Point(r, f.y), cv::Point(f.x, b), cv::Point(r, b),
        cv::Point(f.x, (f.y + b) / 2), cv::Point((f.x + r) / 2, b)})
    EXPECT_TRUE(has_colour(img, p.y, p.x, black)) << "frame pixel " << p;
  EXPECT_FALSE(has_colour(img, f.y + 10, f.x - 3, black)) << "left of the frame";
}

// Every pixel of colour c in column col is within `tolerance` rows of `row`, and some are.
void expect_curve_at(const cv::Mat& img, const cv::Rect& f, int col, int row, cv::Scalar c,
                     const std::string& what, int tolerance = 2) {
  const std::vector<int> rows = rows_with(img, f, col, c);
  ASSERT_FALSE(rows.empty()) << what << ": no pixel of its colour in column " << col;
  for (int r : rows)
    EXPECT_LE(std::abs(r - row), tolerance) << what << ": row " << r << ", want " << row;
}

// Pixels of colour c right of the frame (the legend's side).
int legend_pixels(const cv::Mat& img, const cv::Rect& f, cv::Scalar c) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int col = f.x + f.width + 1; col < img.cols; ++col)
      n += has_colour(img, r, col, c);
  return n;
}

TEST(Plots, StepCurveAndBarsLandOnTheirPixels) {
  Chart c;
  c.title = "test";
  c.x = {"x", 0, 10, 1, 0, {}};
  c.y = {"y", 0, 100, 10, 0, {}};
  Series steps;
  steps.name = "steps";
  steps.colour = series_colour(0);
  steps.points = {{0, 0}, {2, 0}, {2, 50}, {6, 50}, {6, 80}, {10, 80}};
  Series bars;
  bars.name = "bars";
  bars.colour = series_colour(1);
  bars.style = SeriesStyle::kBars;
  bars.bar_width = 1;
  bars.points = {{3.5, 30}};
  c.series = {steps, bars};
  const cv::Mat img = render_chart(c);
  ASSERT_EQ(img.cols, c.width);
  ASSERT_EQ(img.rows, c.height);
  const cv::Rect f = plot_area(c);
  expect_frame(img, f);
  expect_curve_at(img, f, column_of(f, c.x, 1), row_of(f, c.y, 0) - 1, steps.colour, "x=1");
  expect_curve_at(img, f, column_of(f, c.x, 4.5), row_of(f, c.y, 50), steps.colour, "x=4.5");
  expect_curve_at(img, f, column_of(f, c.x, 8), row_of(f, c.y, 80), steps.colour, "x=8");
  // The bar spans x 3 .. 4 and y 0 .. 30.
  EXPECT_TRUE(has_colour(img, row_of(f, c.y, 15), column_of(f, c.x, 3.5), bars.colour));
  EXPECT_TRUE(has_colour(img, row_of(f, c.y, 29), column_of(f, c.x, 3.1), bars.colour));
  EXPECT_FALSE(has_colour(img, row_of(f, c.y, 35), column_of(f, c.x, 3.5), bars.colour));
  EXPECT_FALSE(has_colour(img, row_of(f, c.y, 15), column_of(f, c.x, 4.3), bars.colour));
  EXPECT_FALSE(has_colour(img, row_of(f, c.y, 15), column_of(f, c.x, 2.7), bars.colour));
  // Each legend swatch (26 x 12) shows its series' colour.
  EXPECT_GE(legend_pixels(img, f, steps.colour), 26 * 12);
  EXPECT_GE(legend_pixels(img, f, bars.colour), 26 * 12);
  EXPECT_EQ(legend_pixels(img, f, series_colour(2)), 0);  // no third series
}

TEST(Plots, BadChartsAreRefused) {
  Chart c;
  c.x = {"x", 1, 1, 0.1, 0, {}};
  EXPECT_THROW(render_chart(c), std::invalid_argument);
  c.x = {"x", 0, 1, 0.1, 0, {}};
  c.width = 100;
  EXPECT_THROW(render_chart(c), std::invalid_argument);
}

InstanceResult instance(int obj_id, double adds) {
  InstanceResult r;
  r.obj_id = obj_id;
  r.matched = std::isfinite(adds);
  r.add = r.adds = r.add_s = adds;
  return r;
}

// Class 1: ADD-S 1 and 3 cm and two misses (n = 4); class 2: 5 and 7 cm and a miss (n = 3).
// VOCap's curve (host/eval/auc.h) takes on (d_(k-1), d_k] the accuracy k / n, so at 2 cm class 1
// is at 2/4, class 2 at 1/3, ALL (n = 7: 1, 3, 5, 7 cm) at 2/7; at 6 cm: 2/4, 2/3 and 4/7.
TEST(EvalPlots, AccuracyCurvesAreTheAucCurves) {
  const double inf = std::numeric_limits<double>::infinity();
  EvalOptions o;
  const EvalReport r =
      summarize({instance(1, 0.01), instance(1, 0.03), instance(1, inf), instance(1, inf),
                 instance(2, 0.05), instance(2, 0.07), instance(2, inf)},
                {{1, 0.1}, {2, 0.1}}, o);
  const Chart c = accuracy_chart(r, o, {{1, "box"}}, AccuracyMetric::kAddS);
  ASSERT_EQ(c.series.size(), 3u);
  // AUCs by hand: class 1 (0.01 / 4 + 0.02 / 2 + 0.07 / 2) x 1000 = 47.5; class 2 (0.05 / 3 +
  // 0.02 x 2/3 + 0.03 x 2/3) x 1000 = 50; the legend names them.
  EXPECT_EQ(c.series[0].name, "box 47.50 (n=4)");
  EXPECT_EQ(c.series[1].name, "obj 2 50.00 (n=3)");
  EXPECT_EQ(c.series[2].name.rfind("ALL ", 0), 0u);
  const cv::Mat img = render_chart(c);
  const cv::Rect f = plot_area(c);
  expect_frame(img, f);
  const cv::Scalar black(0, 0, 0);
  const int at2 = column_of(f, c.x, 2), at6 = column_of(f, c.x, 6);
  expect_curve_at(img, f, at2, row_of(f, c.y, 50), c.series[0].colour, "class 1 at 2 cm");
  expect_curve_at(img, f, at2, row_of(f, c.y, 100.0 / 3), c.series[1].colour, "class 2 at 2 cm");
  expect_curve_at(img, f, at2, row_of(f, c.y, 200.0 / 7), black, "ALL at 2 cm", 3);
  expect_curve_at(img, f, at6, row_of(f, c.y, 50), c.series[0].colour, "class 1 at 6 cm");
  expect_curve_at(img, f, at6, row_of(f, c.y, 200.0 / 3), c.series[1].colour, "class 2 at 6 cm");
  expect_curve_at(img, f, at6, row_of(f, c.y, 400.0 / 7), black, "ALL at 6 cm", 3);
  EXPECT_GE(legend_pixels(img, f, c.series[0].colour), 26 * 12);
  EXPECT_GE(legend_pixels(img, f, c.series[1].colour), 26 * 12);
}

// The occlusion figure: bars at each non-empty bin's height, its instances under the axis.
TEST(EvalPlots, OcclusionBarsHaveTheBinsHeights) {
  OcclusionReport occ;
  occ.available = true;
  for (int b = 0; b < kOcclusionBins; ++b) {
    occ.bins[static_cast<size_t>(b)].invisible_min = 0.1 * b;
    occ.bins[static_cast<size_t>(b)].invisible_max = 0.1 * (b + 1);
  }
  occ.bins[2] = {0.2, 0.3, 8, 75, 60};
  const Chart c = occlusion_chart(occ, EvalOptions{});
  ASSERT_EQ(c.x.notes.size(), 10u);
  EXPECT_EQ(c.x.notes[2].second, "n=8");
  EXPECT_NEAR(c.x.notes[2].first, 25, 1e-9);
  const cv::Mat img = render_chart(c);
  const cv::Rect f = plot_area(c);
  // Bin 2 spans 20 .. 30 %: ADD-S < 2 cm at 75 % in 20.8 .. 24.8, the AUC at 60 in 25.2 .. 29.2.
  const int below = column_of(f, c.x, 22.8), auc = column_of(f, c.x, 27.2);
  EXPECT_TRUE(has_colour(img, row_of(f, c.y, 74), below, c.series[0].colour));
  EXPECT_FALSE(has_colour(img, row_of(f, c.y, 76), below, c.series[0].colour));
  EXPECT_TRUE(has_colour(img, row_of(f, c.y, 59), auc, c.series[1].colour));
  EXPECT_FALSE(has_colour(img, row_of(f, c.y, 61), auc, c.series[1].colour));
  EXPECT_TRUE(rows_with(img, f, column_of(f, c.x, 45), c.series[0].colour).empty());  // empty bin
}

}  // namespace
}  // namespace pvn3d::cli
