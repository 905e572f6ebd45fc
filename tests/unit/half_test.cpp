// runtime/half.h against definitions computed independently: every half's value from the IEEE
// formula (ldexp), and float -> half as the nearest half by search over all finite halves, ties to
// the even significand, overflow to infinity.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "runtime/half.h"

namespace pvn3d {
namespace {

// (-1)^s 2^(e - 15) (1 + m / 1024) for normal halves, 2^-14 (m / 1024) for subnormals.
double half_value(uint16_t h) {
  const int sign = h >> 15, e = (h >> 10) & 0x1f, m = h & 0x3ff;
  const double s = sign ? -1.0 : 1.0;
  if (e == 0x1f)
    return m ? std::numeric_limits<double>::quiet_NaN()
             : s * std::numeric_limits<double>::infinity();
  if (e == 0) return s * std::ldexp(m / 1024.0, -14);
  return s * std::ldexp(1.0 + m / 1024.0, e - 15);
}

TEST(Half, EveryHalfWidensToItsValue) {
  for (uint32_t h = 0; h <= 0xffff; ++h) {
    const double want = half_value(static_cast<uint16_t>(h));
    const float got = half_to_float(static_cast<uint16_t>(h));
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(got)) << std::hex << h;
    } else {
      ASSERT_EQ(static_cast<double>(got), want) << std::hex << h;
      EXPECT_EQ(std::signbit(got), (h & 0x8000) != 0) << std::hex << h;
    }
  }
}

TEST(Half, EveryHalfSurvivesTheRoundTrip) {
  for (uint32_t h = 0; h <= 0xffff; ++h) {
    if (std::isnan(half_value(static_cast<uint16_t>(h)))) {
      EXPECT_TRUE(
          std::isnan(half_to_float(float_to_half(half_to_float(static_cast<uint16_t>(h))))));
      continue;
    }
    EXPECT_EQ(float_to_half(half_to_float(static_cast<uint16_t>(h))), h) << std::hex << h;
  }
}

// The nearest finite non-negative half to |x| by binary search over the ordered positive halves,
// ties to the even significand; infinity from 65520 (half way past the largest half, 65504) on.
uint16_t nearest_half(float x) {
  const double a = std::abs(static_cast<double>(x));
  const uint16_t sign = std::signbit(x) ? 0x8000 : 0;
  if (a >= 65520.0) return sign | 0x7c00;
  uint16_t lo = 0, hi = 0x7bff;  // positive finite halves are ordered like their bits
  while (hi - lo > 1) {
    const uint16_t mid = static_cast<uint16_t>((lo + hi) / 2);
    (half_value(mid) <= a ? lo : hi) = mid;
  }
  if (half_value(hi) <= a) lo = hi;
  const uint16_t up = static_cast<uint16_t>(lo + 1);
  if (lo == 0x7bff) return sign | lo;
  const double d_lo = a - half_value(lo), d_up = half_value(up) - a;
  if (d_lo < d_up) return sign | lo;
  if (d_up < d_lo) return sign | up;
  return sign | ((lo & 1) ? up : lo);
}

TEST(Half, FloatsRoundToTheNearestHalfTiesToEven) {
  std::vector<float> xs = {0.0f,
                           -0.0f,
                           1.0f,
                           -2.5f,
                           65504.0f,
                           65519.99f,
                           65520.0f,
                           1e30f,
                           std::ldexp(1.0f, -24),
                           std::ldexp(1.0f, -25),
                           std::ldexp(1.0f, -26),
                           std::ldexp(3.0f, -26),
                           std::ldexp(1.0f, -14),
                           std::ldexp(1023.5f, -24),
                           1.0f + std::ldexp(1.0f, -11),
                           1.0f + std::ldexp(3.0f, -11),
                           std::numeric_limits<float>::denorm_min()};
  // Every tie between two neighbouring halves (both parities) and random values at all scales.
  for (uint16_t h = 0; h < 0x7bff; h += 37) {
    const double mid = (half_value(h) + half_value(static_cast<uint16_t>(h + 1))) / 2;
    xs.push_back(static_cast<float>(mid));
    xs.push_back(std::nextafter(static_cast<float>(mid), 0.0f));
    xs.push_back(std::nextafter(static_cast<float>(mid), 1e9f));
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> mantissa(-1.0f, 1.0f);
  std::uniform_int_distribution<int> exponent(-30, 17);
  for (int i = 0; i < 20000; ++i)
    xs.push_back(std::ldexp(mantissa(rng), exponent(rng)));
  for (float x : xs)
    ASSERT_EQ(float_to_half(x), nearest_half(x)) << x;
}

TEST(Half, NanStaysNanAndInfinityStaysInfinity) {
  EXPECT_TRUE(std::isnan(round_to_half(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(float_to_half(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(float_to_half(-std::numeric_limits<float>::infinity()), 0xfc00);
}

TEST(Half, SpansConvertElementwise) {
  const std::vector<float> v = {0.1f, -3.0f, 70000.0f};
  const std::vector<uint16_t> h = floats_to_halves(v);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[2], 0x7c00);
  const std::vector<float> back = halves_to_floats(h);
  EXPECT_EQ(back[1], -3.0f);
  EXPECT_EQ(static_cast<double>(back[0]), half_value(float_to_half(0.1f)));
}

}  // namespace
}  // namespace pvn3d
