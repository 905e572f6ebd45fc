// How well the predictor's scores tell right poses from wrong ones, per object and pooled: for
// every threshold t of a grid, the share of right poses (ADD-S below EvalOptions::adds_threshold,
// 2 cm) with score >= t (recall: the right poses an application keeps) and the share of the kept
// poses that are right (precision), the share of wrong poses (ADD-S above kWrongAdds, 5 cm, or
// matched to no ground truth) dropped, and the score histograms of right and wrong poses. Poses
// between 2 and 5 cm count in neither histogram nor in the dropped share, but they lower the
// precision: they are kept poses that are not right.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/eval/evaluator.h"

namespace pvn3d {

constexpr double kWrongAdds = 0.05;  // metres
constexpr int kConfidenceBins = 10;  // histogram bins over [0, 1]

struct ThresholdPoint {
  double threshold = 0;
  size_t kept = 0, kept_right = 0, kept_wrong = 0;
  double recall = 0;         // % of right poses kept (100 when there are none)
  double precision = 0;      // % of kept poses that are right (100 when none are kept)
  double wrong_dropped = 0;  // % of wrong poses dropped (100 when there are none)
};

struct ConfidenceClass {
  int obj_id = 0;  // 0: every class
  size_t poses = 0, right = 0, wrong = 0;
  std::vector<ThresholdPoint> curve;  // thresholds 0, 0.05, ..., 0.95
  ThresholdPoint at_default;          // at `threshold` of confidence_report
  std::array<size_t, kConfidenceBins> right_histogram{}, wrong_histogram{};
};

struct ConfidenceReport {
  double threshold = 0;                  // the one at_default is computed at
  std::vector<ConfidenceClass> classes;  // ascending obj_id, classes with predictions
  ConfidenceClass all;
};

ConfidenceReport confidence_report(const std::vector<FrameEvaluation>& frames, double right_adds,
                                   double threshold);
nlohmann::json confidence_json(const ConfidenceReport& report);
// Every prediction: scene_id, im_id, obj_id, score, adds (metres; null: matched no ground
// truth) and the evidence behind the score (null where the predictor has none), for plots.
nlohmann::json poses_json(const std::vector<FrameEvaluation>& frames);
// One line per class (and ALL): poses, right, wrong, recall / precision / wrong dropped at the
// threshold, then the histograms.
std::string confidence_table(const ConfidenceReport& report,
                             const std::map<int, std::string>& names);

}  // namespace pvn3d
