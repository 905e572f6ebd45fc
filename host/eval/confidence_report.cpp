#include "host/eval/confidence_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace pvn3d {

namespace {

constexpr int kCurvePoints = 20;

struct Outcome {
  double score = 0, adds = 0;
};

double percent(size_t part, size_t whole) {
  return whole == 0 ? 100.0 : 100.0 * static_cast<double>(part) / static_cast<double>(whole);
}

ThresholdPoint point_at(const std::vector<Outcome>& outcomes, double threshold, double right_adds,
                        size_t right, size_t wrong) {
  ThresholdPoint p;
  p.threshold = threshold;
  for (const Outcome& o : outcomes) {
    if (o.score < threshold) continue;
    ++p.kept;
    if (o.adds < right_adds) ++p.kept_right;
    if (o.adds > kWrongAdds) ++p.kept_wrong;
  }
  p.recall = percent(p.kept_right, right);
  p.precision = percent(p.kept_right, p.kept);
  p.wrong_dropped = percent(wrong - p.kept_wrong, wrong);
  return p;
}

ConfidenceClass summarize(int obj_id, const std::vector<Outcome>& outcomes, double right_adds,
                          double threshold) {
  ConfidenceClass c;
  c.obj_id = obj_id;
  c.poses = outcomes.size();
  for (const Outcome& o : outcomes) {
    const int bin =
        std::clamp(static_cast<int>(std::floor(o.score * kConfidenceBins)), 0, kConfidenceBins - 1);
    if (o.adds < right_adds) {
      ++c.right;
      ++c.right_histogram[static_cast<size_t>(bin)];
    } else if (o.adds > kWrongAdds) {
      ++c.wrong;
      ++c.wrong_histogram[static_cast<size_t>(bin)];
    }
  }
  for (int i = 0; i < kCurvePoints; ++i)
    c.curve.push_back(
        point_at(outcomes, static_cast<double>(i) / kCurvePoints, right_adds, c.right, c.wrong));
  c.at_default = point_at(outcomes, threshold, right_adds, c.right, c.wrong);
  return c;
}

nlohmann::json point_json(const ThresholdPoint& p) {
  return {{"threshold", p.threshold},
          {"kept", p.kept},
          {"kept_right", p.kept_right},
          {"kept_wrong", p.kept_wrong},
          {"recall_percent", p.recall},
          {"precision_percent", p.precision},
          {"wrong_dropped_percent", p.wrong_dropped}};
}

nlohmann::json class_json(const ConfidenceClass& c) {
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& p : c.curve)
    curve.push_back(point_json(p));
  return {{"obj_id", c.obj_id},
          {"poses", c.poses},
          {"right", c.right},
          {"wrong", c.wrong},
          {"at_threshold", point_json(c.at_default)},
          {"curve", curve},
          {"right_histogram", c.right_histogram},
          {"wrong_histogram", c.wrong_histogram}};
}

std::string histogram_text(const std::array<size_t, kConfidenceBins>& h) {
  std::string s;
  for (size_t i = 0; i < h.size(); ++i)
    s += (i ? " " : "") + std::to_string(h[i]);
  return s;
}

}  // namespace

ConfidenceReport confidence_report(const std::vector<FrameEvaluation>& frames, double right_adds,
                                   double threshold) {
  std::map<int, std::vector<Outcome>> by_class;
  std::vector<Outcome> all;
  for (const FrameEvaluation& f : frames) {
    const auto& poses = f.predictions.poses;
    for (size_t i = 0; i < poses.size() && i < f.pose_adds.size(); ++i) {
      const Outcome o{poses[i].score, f.pose_adds[i]};
      by_class[poses[i].obj_id].push_back(o);
      all.push_back(o);
    }
  }
  ConfidenceReport r;
  r.threshold = threshold;
  for (const auto& [id, outcomes] : by_class)
    r.classes.push_back(summarize(id, outcomes, right_adds, threshold));
  r.all = summarize(0, all, right_adds, threshold);
  return r;
}

nlohmann::json poses_json(const std::vector<FrameEvaluation>& frames) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json out = nlohmann::json::array();
  for (const FrameEvaluation& f : frames) {
    const auto& poses = f.predictions.poses;
    for (size_t i = 0; i < poses.size(); ++i) {
      nlohmann::json evidence = nlohmann::json::object();
      for (const auto& [name, value] : poses[i].evidence)
        evidence[name] = number(value);
      out.push_back({{"scene_id", f.predictions.scene_id},
                     {"im_id", f.predictions.im_id},
                     {"obj_id", poses[i].obj_id},
                     {"score", poses[i].score},
                     {"adds", i < f.pose_adds.size() ? number(f.pose_adds[i]) : nlohmann::json()},
                     {"evidence", evidence}});
    }
  }
  return out;
}

nlohmann::json confidence_json(const ConfidenceReport& r) {
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& c : r.classes)
    classes.push_back(class_json(c));
  return {{"threshold", r.threshold},
          {"wrong_adds_m", kWrongAdds},
          {"bins", kConfidenceBins},
          {"classes", classes},
          {"all", class_json(r.all)}};
}

std::string confidence_table(const ConfidenceReport& r, const std::map<int, std::string>& names) {
  char line[512];
  std::snprintf(line, sizeof line,
                "confidence at threshold %.2f (right: ADD-S < 2 cm, wrong: > 5 cm or no ground "
                "truth; histograms over 10 bins of [0, 1])\n"
                "  %-12s %6s %6s %6s %8s %9s %8s  %-30s  %s\n",
                r.threshold, "object", "poses", "right", "wrong", "recall%", "precision%",
                "dropped%", "right histogram", "wrong histogram");
  std::string out = line;
  auto row = [&](const ConfidenceClass& c) {
    const auto it = names.find(c.obj_id);
    const std::string name =
        c.obj_id == 0 ? "ALL" : (it != names.end() ? it->second : std::to_string(c.obj_id));
    std::snprintf(line, sizeof line, "  %-12s %6zu %6zu %6zu %8.1f %9.1f %8.1f  %-30s  %s\n",
                  name.c_str(), c.poses, c.right, c.wrong, c.at_default.recall,
                  c.at_default.precision, c.at_default.wrong_dropped,
                  histogram_text(c.right_histogram).c_str(),
                  histogram_text(c.wrong_histogram).c_str());
    out += line;
  };
  for (const auto& c : r.classes)
    row(c);
  row(r.all);
  return out;
}

}  // namespace pvn3d
