#include "tests/support/compare.h"

#include <cmath>
#include <cstdio>

namespace pvn3d::test {

std::string Comparison::str() const {
  char buf[256];
  if (!size_ok) return "size mismatch FAIL";
  std::snprintf(buf, sizeof buf, "n=%zu max_abs=%.2e max_rel=%.2e nmse=%.2e bad=%zu nan=%zu %s",
                count, max_abs, max_rel, nmse, mismatches, nans, pass ? "PASS" : "FAIL");
  std::string s = buf;
  if (mismatches) s += " (first bad index " + std::to_string(first_mismatch) + ")";
  return s;
}

Comparison compare(std::span<const float> got, std::span<const float> want, double eps,
                   double nmse_max) {
  Comparison c;
  c.count = want.size();
  if (got.size() != want.size()) {
    c.size_ok = false;
    return c;
  }
  double err2 = 0, ref2 = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    const double g = got[i], w = want[i];
    if (std::isnan(g) || std::isnan(w)) {
      if (c.nans++ == 0 && c.mismatches == 0) c.first_mismatch = i;
      continue;
    }
    const double d = std::fabs(g - w);
    const double scale = std::max(std::fabs(g), std::fabs(w));
    c.max_abs = std::max(c.max_abs, d);
    if (scale > 0) c.max_rel = std::max(c.max_rel, d / scale);
    if (!(d <= eps || d <= eps * scale)) {
      if (c.mismatches++ == 0 && c.nans == 0) c.first_mismatch = i;
    }
    err2 += d * d;
    ref2 += w * w;
  }
  c.nmse = ref2 > 0 ? err2 / ref2 : (err2 > 0 ? INFINITY : 0.0);
  c.pass = c.size_ok && c.count > 0 && c.nans == 0 && c.mismatches == 0 && c.nmse <= nmse_max;
  return c;
}

}  // namespace pvn3d::test
