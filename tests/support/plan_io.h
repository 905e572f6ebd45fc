// Helpers for tests whose graphs take or return i32 tensors (indices, labels), which run_graph()
// does not cover: typed reads of a Plan's outputs and an exact comparison that prints one
// conformance line per case, like PVN3D_EXPECT_CONFORMS.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "runtime/plan.h"

namespace pvn3d::test {

inline std::vector<int32_t> output_i32(const Plan& plan, const std::string& name) {
  std::vector<int32_t> v(plan.output_desc(name).shape.numel());
  plan.read_output(name, v);
  return v;
}

// Number of differing elements (a size mismatch counts as all of them).
inline size_t count_mismatches(const std::vector<int32_t>& got, const std::vector<int32_t>& want,
                               size_t* first = nullptr) {
  if (got.size() != want.size()) return std::max(got.size(), want.size());
  size_t bad = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    if (got[i] != want[i] && bad++ == 0 && first) *first = i;
  }
  return bad;
}

}  // namespace pvn3d::test

// Asserts that two i32 vectors are equal and prints one line per case.
#define PVN3D_EXPECT_EXACT(label, got, want)                                                     \
  do {                                                                                           \
    size_t pvn3d_first_ = 0;                                                                     \
    const size_t pvn3d_bad_ = ::pvn3d::test::count_mismatches((got), (want), &pvn3d_first_);     \
    std::printf("[conformance] %-60s n=%zu bad=%zu %s\n", std::string(label).c_str(),            \
                (want).size(), pvn3d_bad_, pvn3d_bad_ ? "FAIL" : "PASS");                        \
    EXPECT_EQ(pvn3d_bad_, 0u) << (label) << ": first difference at " << pvn3d_first_ << " (got " \
                              << ((got).size() > pvn3d_first_ ? (got)[pvn3d_first_] : -999)      \
                              << ", want "                                                       \
                              << ((want).size() > pvn3d_first_ ? (want)[pvn3d_first_] : -999)    \
                              << ")";                                                            \
  } while (0)

namespace pvn3d::test {

// Bit-exact comparison of floats (their bit patterns as i32), printed like the other conformance
// lines: for ops that must reproduce their reference's arithmetic exactly.
inline void expect_bit_exact(const std::string& label, const std::vector<float>& got,
                             const std::vector<float>& want) {
  std::vector<int32_t> g(got.size()), w(want.size());
  std::memcpy(g.data(), got.data(), got.size() * 4);
  std::memcpy(w.data(), want.data(), want.size() * 4);
  PVN3D_EXPECT_EXACT(label, g, w);
}

}  // namespace pvn3d::test
