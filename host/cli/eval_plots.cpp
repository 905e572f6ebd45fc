#include "host/cli/eval_plots.h"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "host/cli/output_paths.h"
#include "host/eval/auc.h"
#include "host/io/file_error.h"

namespace fs = std::filesystem;

namespace pvn3d::cli {

namespace {

const cv::Scalar kAllColour(0, 0, 0);
const cv::Scalar kRightColour(60, 160, 40), kWrongColour(40, 40, 210), kThresholdColour(120, 0, 90);

std::string class_name(const std::map<int, std::string>& names, int obj_id) {
  const auto it = names.find(obj_id);
  return it != names.end() ? it->second : "obj " + std::to_string(obj_id);
}

// The step curve VOCap integrates, in cm and %: (recall[i-1], accuracy[i]) to (recall[i],
// accuracy[i]) for every step, joined by the vertical rises.
std::vector<cv::Point2d> step_points(const VocapCurve& c, double max_distance_m) {
  std::vector<cv::Point2d> pts;
  if (c.recall.empty()) return {{0, 0}, {100 * max_distance_m, 0}};
  pts.emplace_back(0, 0);
  for (size_t i = 1; i < c.recall.size(); ++i) {
    pts.emplace_back(100 * c.recall[i - 1], 100 * c.accuracy[i]);
    pts.emplace_back(100 * c.recall[i], 100 * c.accuracy[i]);
  }
  return pts;
}

std::string format(const char* f, double a) {
  char s[64];
  std::snprintf(s, sizeof s, f, a);
  return s;
}

}  // namespace

Chart accuracy_chart(const EvalReport& report, const EvalOptions& options,
                     const std::map<int, std::string>& names, AccuracyMetric metric) {
  const bool adds = metric == AccuracyMetric::kAddS;
  Chart c;
  c.title = adds ? "ADD-S accuracy (its area is the ADD-S AUC)"
                 : "ADD(S) accuracy (its area is the ADD(S) AUC)";
  // VOCap closes every curve at 0.1 m whatever the cut-off (host/eval/auc.h).
  c.x = {adds ? "ADD-S threshold (cm)" : "ADD(S) threshold (cm)", 0, 10, 1, 0, {}};
  c.y = {"instances below the threshold (%)", 0, 100, 10, 0, {}};
  auto series = [&](const std::string& name, int obj_id, const ClassMetrics& m, cv::Scalar colour,
                    int thickness) {
    std::vector<double> d;
    for (const InstanceResult& r : report.instances)
      if (obj_id == 0 || r.obj_id == obj_id) d.push_back(adds ? r.adds : r.add_s);
    Series s;
    s.name = name + format(" %.2f", adds ? m.adds_auc : m.add_s_auc) +
             " (n=" + std::to_string(m.instances) + ")";
    s.colour = colour;
    s.thickness = thickness;
    s.points = step_points(vocap_curve(d, options.auc_max_distance), 0.1);
    return s;
  };
  for (size_t i = 0; i < report.classes.size(); ++i) {
    const ClassMetrics& m = report.classes[i];
    c.series.push_back(series(class_name(names, m.obj_id), m.obj_id, m, series_colour(i), 2));
  }
  c.series.push_back(series("ALL", 0, report.all, kAllColour, 3));
  return c;
}

Chart confidence_chart(const ConfidenceReport& report) {
  const ConfidenceClass& all = report.all;
  Chart c;
  c.title = "Confidence of right (ADD-S < 2 cm) and wrong (> 5 cm) poses, every class";
  c.x = {"confidence", 0, 1, 0.1, 1, {}};
  c.y = {"share of the group's poses (%)", 0, 100, 10, 0, {}};
  Series right, wrong;
  right.name = "right (" + std::to_string(all.right) + " poses)";
  wrong.name = "wrong (" + std::to_string(all.wrong) + " poses)";
  right.colour = kRightColour;
  wrong.colour = kWrongColour;
  right.style = wrong.style = SeriesStyle::kBars;
  right.bar_width = wrong.bar_width = 0.4 / kConfidenceBins;
  for (int b = 0; b < kConfidenceBins; ++b) {
    const double centre = (b + 0.5) / kConfidenceBins;
    const auto share = [](size_t k, size_t n) {
      return n == 0 ? 0.0 : 100.0 * static_cast<double>(k) / static_cast<double>(n);
    };
    right.points.emplace_back(centre - 0.21 / kConfidenceBins,
                              share(all.right_histogram[static_cast<size_t>(b)], all.right));
    wrong.points.emplace_back(centre + 0.21 / kConfidenceBins,
                              share(all.wrong_histogram[static_cast<size_t>(b)], all.wrong));
  }
  Series threshold;
  threshold.name = "threshold " + format("%.2f", report.threshold);
  threshold.colour = kThresholdColour;
  threshold.points = {{report.threshold, 0}, {report.threshold, 100}};
  c.series = {right, wrong, threshold};
  return c;
}

Chart occlusion_chart(const OcclusionReport& report, const EvalOptions& options) {
  Chart c;
  c.title = report.available ? "Accuracy by occlusion"
                             : "Accuracy by occlusion: no visib_fract (scene_gt_info.json)";
  c.x = {"invisible share of the surface (%); n: instances in the bin", 0, 100, 10, 0, {}};
  c.y = {"%, AUC", 0, 100, 10, 0, {}};
  Series below, auc;
  below.name = "ADD-S<" + format("%g", options.adds_threshold * 100) + "cm (%)";
  auc.name = "ADD-S AUC";
  below.colour = series_colour(0);
  auc.colour = series_colour(1);
  below.style = auc.style = SeriesStyle::kBars;
  below.bar_width = auc.bar_width = 4;
  for (const OcclusionBin& b : report.bins) {
    const double centre = 50 * (b.invisible_min + b.invisible_max);
    c.x.notes.emplace_back(centre, "n=" + std::to_string(b.instances));
    if (b.instances == 0) continue;
    below.points.emplace_back(centre - 2.2, b.adds_below);
    auc.points.emplace_back(centre + 2.2, b.adds_auc);
  }
  c.series = {below, auc};
  return c;
}

std::vector<std::string> eval_plot_paths(const std::string& dir) {
  std::vector<std::string> out;
  for (const char* name :
       {"adds_accuracy.png", "add_s_accuracy.png", "confidence.png", "occlusion.png"})
    out.push_back((fs::path(dir) / name).string());
  return out;
}

void prepare_plot_dir(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    if (!fs::create_directory(dir, ec))
      throw FileError(dir, "cannot make the folder (--plot): " +
                               (ec ? ec.message() : std::string("unknown reason")));
  } else if (!fs::is_directory(dir, ec)) {
    throw FileError(dir, "is not a folder (--plot names the folder the PNGs go to)");
  }
  std::vector<NamedPath> outputs;
  for (const std::string& p : eval_plot_paths(dir))
    outputs.push_back({"--plot", p});
  check_outputs(outputs);
}

void write_eval_plots(const std::string& dir, const EvalReport& report, const EvalOptions& options,
                      const std::map<int, std::string>& names, const ConfidenceReport& confidence,
                      const OcclusionReport& occlusion) {
  const std::vector<std::string> paths = eval_plot_paths(dir);
  write_png(paths[0], render_chart(accuracy_chart(report, options, names, AccuracyMetric::kAddS)));
  write_png(paths[1],
            render_chart(accuracy_chart(report, options, names, AccuracyMetric::kAddOrAddS)));
  write_png(paths[2], render_chart(confidence_chart(confidence)));
  write_png(paths[3], render_chart(occlusion_chart(occlusion, options)));
}

}  // namespace pvn3d::cli
