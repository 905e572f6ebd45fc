// The AUC that PVN3D, DenseFusion and PoseCNN report on YCB-Video: `cal_auc` + `VOCap` of the
// YCB-Video toolbox as PVN3D ports it (docs/pvn3d-notes.md section 7.2), reproduced
// step by step, quirks included, because the published numbers mean this rule:
//   1. distances > max_distance (0.1 m) become infinite; sort ascending; acc_k = k / n, computed
//      in float32 as numpy does (cumsum of float32 ones, divided by n);
//   2. keep the finite entries: mrec = [0, d_1..d_m, 0.1], mpre = [0, acc_1..acc_m, acc_m];
//   3. AUC = 100 * 10 * sum over the indices i where mrec changes of (mrec_i - mrec_{i-1}) mpre_i.
// Each step takes the accuracy of the first of equal distances at its right end, so [0.05] gives
// 100 (not 50), [0.1] gives 100, 0, 0.01, ..., 0.1 gives 59.09, and [0.03, 0.03] gives 85.
#pragma once

#include <span>
#include <vector>

namespace pvn3d {

// The curve VOCap integrates (steps 1 and 2 above): points (recall[i], accuracy[i]), i = 0..m+1,
// recall = [0, d_1..d_m, 0.1] in metres, accuracy = [0, acc_1..acc_m, acc_m] in [0, 1]. On
// (recall[i-1], recall[i]] the curve is accuracy[i] (the step's right end); the AUC is its area
// over [0, 0.1] times 1000. Empty when no distance is <= max_distance (the AUC is then 0). The
// same checks as vocap_auc. The plots of `pvn3d eval --plot` draw this curve, so a plotted curve
// and a printed AUC cannot disagree.
struct VocapCurve {
  std::vector<double> recall, accuracy;
};
VocapCurve vocap_curve(std::span<const double> distances, double max_distance = 0.1);
// 100 x 10 x the area under the curve (vocap_auc is this of vocap_curve).
double vocap_area(const VocapCurve& curve);

// `max_distance` is cal_auc's max_dis: only the cut-off to infinity. VOCap itself always closes
// the curve at 0.1 and scales by 10, so other values give what the official code gives, not an
// area over [0, max_distance].
// In [0, 100] for max_distance <= 0.1. An empty list, or one with every distance > max_distance,
// gives 0. Throws std::invalid_argument for a negative or NaN distance (+infinity is a valid
// failure).
double vocap_auc(std::span<const double> distances, double max_distance = 0.1);

// 100 x the fraction of distances strictly below `threshold` (ADD-S < 2 cm, ADD < 0.1 d); 0 for
// an empty list.
double percent_below(std::span<const double> distances, double threshold);

}  // namespace pvn3d
