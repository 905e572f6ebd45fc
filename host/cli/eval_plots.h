// The figures of `pvn3d eval --plot DIR` (host/cli/plots.h draws them):
//   adds_accuracy.png   the share of instances with ADD-S below a threshold, 0 to 10 cm, a line
//                       per class and ALL (black): the curve whose area is eval's ADD-S AUC
//                       (host/eval/auc.h vocap_curve, the code the AUC is computed with)
//   add_s_accuracy.png  the same for ADD(S)
//   confidence.png      the confidence histograms of right (ADD-S < 2 cm) and wrong (> 5 cm)
//                       poses of every class, as shares of each, and the threshold
//                       (host/eval/confidence_report.h)
//   occlusion.png       ADD-S < 2 cm and ADD-S AUC per bin of the invisible share of the
//                       surface, with each bin's instances (host/eval/occlusion_report.h)
#pragma once

#include <map>
#include <string>
#include <vector>

#include "host/cli/plots.h"
#include "host/eval/confidence_report.h"
#include "host/eval/evaluator.h"
#include "host/eval/occlusion_report.h"

namespace pvn3d::cli {

enum class AccuracyMetric { kAddS, kAddOrAddS };

Chart accuracy_chart(const EvalReport& report, const EvalOptions& options,
                     const std::map<int, std::string>& names, AccuracyMetric metric);
Chart confidence_chart(const ConfidenceReport& report);
Chart occlusion_chart(const OcclusionReport& report, const EvalOptions& options);

// The files write_eval_plots writes into `dir`, in order.
std::vector<std::string> eval_plot_paths(const std::string& dir);
// Makes `dir` if it is missing (its parent must exist) and checks that the files can be written
// there, before the evaluation runs: FileError naming the folder and --plot otherwise.
void prepare_plot_dir(const std::string& dir);
void write_eval_plots(const std::string& dir, const EvalReport& report, const EvalOptions& options,
                      const std::map<int, std::string>& names, const ConfidenceReport& confidence,
                      const OcclusionReport& occlusion);

}  // namespace pvn3d::cli
