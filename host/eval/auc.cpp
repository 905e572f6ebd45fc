#include "host/eval/auc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace pvn3d {

VocapCurve vocap_curve(std::span<const double> distances, double max_distance) {
  const size_t n = distances.size();
  std::vector<double> d(distances.begin(), distances.end());
  for (double& x : d) {
    if (std::isnan(x) || x < 0) {
      throw std::invalid_argument("vocap_auc: distances must be >= 0 (got " + std::to_string(x) +
                                  ")");
    }
    if (x > max_distance) x = std::numeric_limits<double>::infinity();
  }
  std::sort(d.begin(), d.end());
  const size_t m = static_cast<size_t>(
      std::count_if(d.begin(), d.end(), [](double x) { return std::isfinite(x); }));
  VocapCurve c;
  if (m == 0) return c;
  // numpy: np.cumsum(np.ones(n), dtype=float32) / n stays float32; k is exact in float32 up to
  // 2^24 and the quotient is rounded once.
  auto acc = [n](size_t k) {
    return static_cast<double>(static_cast<float>(k) / static_cast<float>(n));
  };
  std::vector<double>& mrec = c.recall;
  std::vector<double>& mpre = c.accuracy;
  mrec.resize(m + 2);
  mpre.resize(m + 2);
  mrec[0] = 0.0;
  mpre[0] = 0.0;
  for (size_t k = 1; k <= m; ++k) {
    mrec[k] = d[k - 1];
    mpre[k] = acc(k);
  }
  mrec[m + 1] = 0.1;  // VOCap appends 0.1 whatever cal_auc's max_dis is
  mpre[m + 1] = mpre[m];
  // The toolbox's running maximum runs over indices 1..m-1 only; it changes nothing because the
  // accuracy never decreases, and is kept for fidelity.
  for (size_t i = 1; i < m; ++i)
    mpre[i] = std::max(mpre[i], mpre[i - 1]);
  return c;
}

double vocap_area(const VocapCurve& c) {
  double ap = 0.0;
  for (size_t i = 1; i < c.recall.size(); ++i) {
    if (c.recall[i] != c.recall[i - 1]) ap += (c.recall[i] - c.recall[i - 1]) * c.accuracy[i];
  }
  return ap * 10.0 * 100.0;
}

double vocap_auc(std::span<const double> distances, double max_distance) {
  return vocap_area(vocap_curve(distances, max_distance));
}

double percent_below(std::span<const double> distances, double threshold) {
  if (distances.empty()) return 0.0;
  const auto k = std::count_if(distances.begin(), distances.end(),
                               [threshold](double x) { return x < threshold; });
  return 100.0 * static_cast<double>(k) / static_cast<double>(distances.size());
}

}  // namespace pvn3d
