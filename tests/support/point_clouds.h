// Point clouds (3 x N, metres, row 0 = x) for the point-op tests, and reading i32 outputs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/plan.h"
#include "tests/support/random.h"

namespace pvn3d::test {

// Uniform in a cube of side 2 * half around (cx, cy, cz): by default a 0.2 m box 0.5 m in front
// of the camera, away from the origin that FPS skips.
inline std::vector<float> random_cloud(int64_t n, const std::string& tag, float half = 0.1f,
                                       float cx = 0.0f, float cy = 0.0f, float cz = 0.5f) {
  std::vector<float> xyz = random_uniform(static_cast<size_t>(3 * n), tag, -half, half);
  for (int64_t i = 0; i < n; ++i) {
    xyz[i] += cx;
    xyz[n + i] += cy;
    xyz[2 * n + i] += cz;
  }
  return xyz;
}

// Every point the same.
inline std::vector<float> identical_cloud(int64_t n, float x, float y, float z) {
  std::vector<float> xyz(static_cast<size_t>(3 * n));
  for (int64_t i = 0; i < n; ++i) {
    xyz[i] = x;
    xyz[n + i] = y;
    xyz[2 * n + i] = z;
  }
  return xyz;
}

// Points on a lattice of 1/8 m steps (a 5 x 5 x ... block at z >= 1 m): distances are exact in
// float, so many of them tie exactly and the lowest-index rule decides.
inline std::vector<float> lattice_cloud(int64_t n) {
  std::vector<float> xyz(static_cast<size_t>(3 * n));
  for (int64_t i = 0; i < n; ++i) {
    xyz[i] = 0.125f * static_cast<float>(i % 5);
    xyz[n + i] = 0.125f * static_cast<float>((i / 5) % 5);
    xyz[2 * n + i] = 1.0f + 0.125f * static_cast<float>(i / 25);
  }
  return xyz;
}

// The first `distinct` points repeated until n (np.pad 'wrap', as the dataset pads small clouds).
inline std::vector<float> wrapped_cloud(int64_t n, int64_t distinct, const std::string& tag) {
  const std::vector<float> base = random_cloud(distinct, tag);
  std::vector<float> xyz(static_cast<size_t>(3 * n));
  for (int64_t r = 0; r < 3; ++r)
    for (int64_t i = 0; i < n; ++i)
      xyz[r * n + i] = base[r * distinct + i % distinct];
  return xyz;
}

inline std::vector<int32_t> read_i32(const Plan& plan, const std::string& name) {
  std::vector<int32_t> v(static_cast<size_t>(plan.output_desc(name).shape.numel()));
  plan.read_output(name, v);
  return v;
}

// "identical" or "first difference at i: got a, want b", for index outputs compared exactly.
inline std::string index_diff(const std::vector<int32_t>& got, const std::vector<int32_t>& want) {
  if (got.size() != want.size())
    return "size " + std::to_string(got.size()) + " instead of " + std::to_string(want.size());
  for (size_t i = 0; i < got.size(); ++i)
    if (got[i] != want[i])
      return "first difference at " + std::to_string(i) + ": got " + std::to_string(got[i]) +
             ", want " + std::to_string(want[i]);
  return "identical";
}

}  // namespace pvn3d::test
