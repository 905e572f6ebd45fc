// The accuracy by occlusion, as PVN3D's occlusion figure plots it (the paper, Figure 5: ADD-S
// < 2 cm against the invisible share of the object): every evaluated ground-truth instance goes
// to the bin of its invisible share 1 - visib_fract (BOP's scene_gt_info.json), ten bins of 10 %:
// [0, 10 %), [10 %, 20 %), ..., [90 %, 100 %]; per bin the instances, the share with ADD-S below
// EvalOptions::adds_threshold (2 cm) and the ADD-S AUC (host/eval/auc.h) of its instances.
// A share on a bin edge goes to the upper bin (10 % invisible is in [10 %, 20 %)), with a
// tolerance of 1e-9 so that 1 - 0.9 counts as 0.1.
#pragma once

#include <array>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "host/eval/evaluator.h"

namespace pvn3d {

constexpr int kOcclusionBins = 10;

struct OcclusionBin {
  double invisible_min = 0, invisible_max = 0;  // the bin's range of 1 - visib_fract
  size_t instances = 0;
  double adds_below = 0;  // % of its instances with ADD-S < adds_threshold (0 when empty)
  double adds_auc = 0;    // 0..100 (0 when empty)
};

struct OcclusionReport {
  bool available = false;  // false: no instance has a visib_fract (no scene_gt_info.json)
  std::array<OcclusionBin, kOcclusionBins> bins{};
  size_t without_visib = 0;  // instances without a visib_fract, in no bin
};

// The bin of an invisible share (0 .. kOcclusionBins - 1), with the edge rule above.
int occlusion_bin(double visib_fract);

OcclusionReport occlusion_report(const std::vector<InstanceResult>& instances,
                                 const EvalOptions& options);
nlohmann::json occlusion_json(const OcclusionReport& report);
// One line per bin: range, instances, ADD-S < 2 cm, ADD-S AUC.
std::string occlusion_table(const OcclusionReport& report, const EvalOptions& options);

}  // namespace pvn3d
