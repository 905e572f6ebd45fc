#include "host/eval/occlusion_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "host/eval/auc.h"

namespace pvn3d {

int occlusion_bin(double visib_fract) {
  const double invisible = 1.0 - visib_fract;
  const int bin = static_cast<int>(std::floor(invisible * kOcclusionBins + 1e-9));
  return std::clamp(bin, 0, kOcclusionBins - 1);
}

OcclusionReport occlusion_report(const std::vector<InstanceResult>& instances,
                                 const EvalOptions& options) {
  OcclusionReport r;
  std::array<std::vector<double>, kOcclusionBins> adds;
  for (const InstanceResult& i : instances) {
    if (std::isnan(i.visib_fract)) {
      ++r.without_visib;
      continue;
    }
    adds[static_cast<size_t>(occlusion_bin(i.visib_fract))].push_back(i.adds);
  }
  r.available = r.without_visib < instances.size();
  for (int b = 0; b < kOcclusionBins; ++b) {
    OcclusionBin& bin = r.bins[static_cast<size_t>(b)];
    const std::vector<double>& d = adds[static_cast<size_t>(b)];
    bin.invisible_min = static_cast<double>(b) / kOcclusionBins;
    bin.invisible_max = static_cast<double>(b + 1) / kOcclusionBins;
    bin.instances = d.size();
    bin.adds_below = percent_below(d, options.adds_threshold);
    bin.adds_auc = vocap_auc(d, options.auc_max_distance);
  }
  return r;
}

nlohmann::json occlusion_json(const OcclusionReport& report) {
  nlohmann::json bins = nlohmann::json::array();
  for (const OcclusionBin& b : report.bins)
    bins.push_back({{"invisible_min", b.invisible_min},
                    {"invisible_max", b.invisible_max},
                    {"instances", b.instances},
                    {"adds_below_percent", b.adds_below},
                    {"adds_auc", b.adds_auc}});
  return {{"available", report.available},
          {"instances_without_visib_fract", report.without_visib},
          {"bins", bins}};
}

std::string occlusion_table(const OcclusionReport& report, const EvalOptions& options) {
  if (!report.available) return "by occlusion: no visib_fract (scene_gt_info.json) to bin by\n";
  char line[160];
  std::snprintf(line, sizeof line,
                "by occlusion (invisible share of the surface, 1 - visib_fract):\n"
                "  %-10s %9s  ADD-S<%gcm  ADD-S AUC\n",
                "invisible", "instances", options.adds_threshold * 100);
  std::string out = line;
  for (const OcclusionBin& b : report.bins) {
    char range[32];
    std::snprintf(range, sizeof range, "%.0f-%.0f %%", b.invisible_min * 100,
                  b.invisible_max * 100);
    if (b.instances == 0)
      std::snprintf(line, sizeof line, "  %-10s %9zu  %9s  %9s\n", range, b.instances, "-", "-");
    else
      std::snprintf(line, sizeof line, "  %-10s %9zu  %8.1f%%  %9.2f\n", range, b.instances,
                    b.adds_below, b.adds_auc);
    out += line;
  }
  if (report.without_visib > 0)
    out += "  (" + std::to_string(report.without_visib) + " instances without a visib_fract)\n";
  return out;
}

}  // namespace pvn3d
