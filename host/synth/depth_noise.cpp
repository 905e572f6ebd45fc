#include "host/synth/depth_noise.h"

#include <algorithm>
#include <cmath>

namespace pvn3d::synth {

std::vector<float> sensor_depth(const std::vector<float>& z,
                                const std::vector<float>& cos_incidence, int width, int height,
                                const DepthNoiseOptions& o, Rng& rng) {
  std::vector<float> out(z.size(), 0.f);
  const double cos_start = std::cos(o.grazing_start_deg * 3.14159265358979 / 180);
  const double cos_end = std::cos(o.grazing_end_deg * 3.14159265358979 / 180);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      const float zi = z[i];
      if (!std::isfinite(zi)) continue;
      if (!o.enabled) {
        out[i] = zi;
        continue;
      }
      bool edge = false;
      const double jump = std::max(o.edge_jump, 0.03 * zi);
      for (int dy = -1; dy <= 1 && !edge; ++dy) {
        for (int dx = -1; dx <= 1 && !edge; ++dx) {
          const int xn = x + dx, yn = y + dy;
          if (xn < 0 || yn < 0 || xn >= width || yn >= height) continue;
          const float zn = z[static_cast<size_t>(yn) * width + xn];
          edge = !std::isfinite(zn) || std::abs(zn - zi) > jump;
        }
      }
      // Draw every random number for every pixel, so one decision does not shift the others.
      const double u_edge = rng.uniform(), u_graze = rng.uniform(), u_drop = rng.uniform();
      const double n = rng.normal();
      if (edge && u_edge < o.edge_drop) continue;
      const double c = cos_incidence[i];
      const double p_graze = c >= cos_start ? 0
                             : c <= cos_end ? 1
                                            : (cos_start - c) / (cos_start - cos_end);
      if (u_graze < p_graze) continue;
      if (u_drop < o.dropout) continue;
      const double dz = zi - o.z_ref;
      out[i] = static_cast<float>(zi + n * (o.sigma_base + o.sigma_quad * dz * dz));
    }
  }
  return out;
}

}  // namespace pvn3d::synth
