#include "host/synth/texture.h"

#include <cmath>
#include <cstdint>

namespace pvn3d::synth {

namespace {

// A 32-bit integer hash (lowbias32, public domain) of a lattice point and the seed.
uint32_t hash(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B9u;
  for (uint32_t v :
       {static_cast<uint32_t>(x), static_cast<uint32_t>(y), static_cast<uint32_t>(z)}) {
    h ^= v + 0x7F4A7C15u + (h << 6) + (h >> 2);
    h ^= h >> 16;
    h *= 0x7FEB352Du;
    h ^= h >> 15;
    h *= 0x846CA68Bu;
    h ^= h >> 16;
  }
  return h;
}

float lattice(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  return static_cast<float>(hash(x, y, z, seed) >> 8) * (1.0f / 16777216.0f);
}

float smooth(float t) {
  return t * t * (3.f - 2.f * t);
}

float fbm(const Eigen::Vector3f& p, unsigned seed) {
  float sum = 0, amp = 0.5f, norm = 0;
  Eigen::Vector3f q = p;
  for (int o = 0; o < 3; ++o) {
    sum += amp * value_noise(q, seed + static_cast<unsigned>(o));
    norm += amp;
    amp *= 0.5f;
    q *= 2.03f;
  }
  return sum / norm;
}

}  // namespace

float value_noise(const Eigen::Vector3f& p, unsigned seed) {
  const float fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int32_t x = static_cast<int32_t>(fx), y = static_cast<int32_t>(fy),
                z = static_cast<int32_t>(fz);
  const float tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  float c[2][2];
  for (int j = 0; j < 2; ++j) {
    for (int k = 0; k < 2; ++k) {
      const float a = lattice(x, y + j, z + k, seed), b = lattice(x + 1, y + j, z + k, seed);
      c[j][k] = a + (b - a) * tx;
    }
  }
  const float c0 = c[0][0] + (c[1][0] - c[0][0]) * ty;
  const float c1 = c[0][1] + (c[1][1] - c[0][1]) * ty;
  return c0 + (c1 - c0) * tz;
}

Eigen::Vector3f albedo(const Texture& t, const Eigen::Vector3f& p_object) {
  const Eigen::Vector3f p = p_object / t.scale;
  float mix = 0;  // 0 -> colour a, 1 -> colour b
  switch (t.pattern) {
    case Pattern::kStripes: {
      // A quarter-period phase keeps band edges off the faces of objects whose size is a
      // multiple of the period (which would flicker between the two colours).
      const float s = p.dot(t.axis) / t.period + 0.25f;
      mix = (s - std::floor(s)) < 0.5f ? 0.f : 1.f;
      break;
    }
    case Pattern::kCheckers: {
      const int k = static_cast<int>(std::floor(p.x() / t.period + 0.25f)) +
                    static_cast<int>(std::floor(p.y() / t.period + 0.25f)) +
                    static_cast<int>(std::floor(p.z() / t.period + 0.25f));
      mix = (k & 1) ? 1.f : 0.f;
      break;
    }
    case Pattern::kNoise:
      mix = fbm(p / t.period, t.seed);
      mix = std::fmin(1.f, std::fmax(0.f, (mix - 0.5f) * 2.5f + 0.5f));  // more contrast
      break;
    case Pattern::kWood: {
      const float s = p.dot(t.axis) / t.period + 1.5f * fbm(p / (4 * t.period), t.seed);
      mix = 0.5f + 0.5f * std::sin(6.2831853f * s);
      break;
    }
  }
  Eigen::Vector3f c = t.a + (t.b - t.a) * mix;
  if (t.grain > 0) c *= 1.f - t.grain + t.grain * 2.f * value_noise(p / 0.004f, t.seed + 17u);
  return c.cwiseMax(0.f).cwiseMin(1.f);
}

Eigen::Vector3f hsv_colour(double h, double s, double v) {
  const double c = v * s, hp = std::fmod(h, 1.0) * 6, x = c * (1 - std::abs(std::fmod(hp, 2) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) {
    r = c, g = x;
  } else if (hp < 2) {
    r = x, g = c;
  } else if (hp < 3) {
    g = c, b = x;
  } else if (hp < 4) {
    g = x, b = c;
  } else if (hp < 5) {
    r = x, b = c;
  } else {
    r = c, b = x;
  }
  const double m = v - c;
  return Eigen::Vector3f(r + m, g + m, b + m);
}

}  // namespace pvn3d::synth
