// Comparison of a device result with its CPU reference, as the conformance suite defines a pass:
// every element within 1e-3 absolute or 1e-3 relative, NMSE = sum (a-b)^2 / sum b^2 <= 1e-7, and
// no NaN anywhere.
#pragma once

#include <cstddef>
#include <span>
#include <string>

namespace pvn3d::test {

struct Comparison {
  size_t count = 0;
  size_t mismatches = 0;  // elements outside the abs/rel tolerance
  size_t nans = 0;
  size_t first_mismatch = 0;
  double max_abs = 0;
  double max_rel = 0;
  double nmse = 0;
  bool size_ok = true;
  bool pass = false;
  std::string str() const;  // "n=17000 max_abs=1.2e-06 max_rel=3e-05 nmse=2e-13 PASS"
};

Comparison compare(std::span<const float> got, std::span<const float> want, double eps = 1e-3,
                   double nmse_max = 1e-7);

}  // namespace pvn3d::test

// Asserts a conformance pass and prints one line per case.
#define PVN3D_EXPECT_CONFORMS(label, got, want)                                                    \
  do {                                                                                             \
    const ::pvn3d::test::Comparison pvn3d_cmp_ = ::pvn3d::test::compare((got), (want));            \
    std::printf("[conformance] %-60s %s\n", std::string(label).c_str(), pvn3d_cmp_.str().c_str()); \
    EXPECT_TRUE(pvn3d_cmp_.pass) << (label) << ": " << pvn3d_cmp_.str();                           \
  } while (0)
