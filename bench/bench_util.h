// Small helpers shared by the bench tools: statistics. (Options: host/cli/cli_options.h.)
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace pvn3d::bench {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace pvn3d::bench
