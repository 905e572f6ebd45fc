// Deterministic random test data.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace pvn3d::test {

// Uniform in [lo, hi), from a seed derived from `tag` so every case has its own fixed data.
inline std::vector<float> random_uniform(size_t n, const std::string& tag, float lo = -1.0f,
                                         float hi = 1.0f) {
  std::seed_seq seq(tag.begin(), tag.end());
  std::mt19937 rng(seq);
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (float& x : v)
    x = d(rng);
  return v;
}

}  // namespace pvn3d::test
