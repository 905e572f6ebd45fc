// The rasteriser on scenes whose pixels can be counted by hand.
#include "host/synth/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pvn3d::synth {
namespace {

// f = 100, principal point at pixel (50, 50) of a 101 x 101 image.
PinholeCamera camera() {
  PinholeCamera c;
  c.width = 101;
  c.height = 101;
  c.fx = c.fy = 100;
  c.cx = c.cy = 50;
  return c;
}

// A square of side s at depth z facing the camera (two triangles).
Mesh square(float s, float z) {
  Mesh m;
  const float h = s / 2;
  m.positions = {{-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

const Eigen::Matrix3f I = Eigen::Matrix3f::Identity();
const Eigen::Vector3f O = Eigen::Vector3f::Zero();

TEST(Rasterizer, SquareCoversTheExpectedPixelCentres) {
  // Side 0.2 at z = 1 spans u in [50 - 10, 50 + 10]: pixel centres 40..60, 21 x 21, edges
  // included; the shared diagonal is not counted twice.
  GBuffer g(101, 101);
  rasterize(camera(), square(0.2f, 1.f), I, O, 3, g);
  int covered = 0;
  for (int y = 0; y < 101; ++y)
    for (int x = 0; x < 101; ++x)
      if (g.id[y * 101 + x] == 3) {
        ++covered;
        EXPECT_TRUE(x >= 40 && x <= 60 && y >= 40 && y <= 60) << x << "," << y;
        EXPECT_FLOAT_EQ(g.depth[y * 101 + x], 1.f);
      }
  EXPECT_EQ(covered, 21 * 21);
  std::vector<uint8_t> mask(101 * 101, 0);
  EXPECT_EQ(rasterize_coverage(camera(), square(0.2f, 1.f), I, O, mask), 21u * 21u);
}

TEST(Rasterizer, NearerSurfaceWinsWhateverTheOrder) {
  for (int order = 0; order < 2; ++order) {
    GBuffer g(101, 101);
    const Mesh near = square(0.1f, 1.f), far = square(0.8f, 2.f);  // +-5 px, +-20 px
    if (order == 0) {
      rasterize(camera(), far, I, O, 1, g);
      rasterize(camera(), near, I, O, 2, g);
    } else {
      rasterize(camera(), near, I, O, 2, g);
      rasterize(camera(), far, I, O, 1, g);
    }
    EXPECT_EQ(g.id[50 * 101 + 50], 2);
    EXPECT_EQ(g.depth[50 * 101 + 50], 1.f);
    EXPECT_EQ(g.id[50 * 101 + 62],
              1);  // u = 62: outside the near square (45..55), inside the far one (30..70)
    EXPECT_EQ(g.depth[50 * 101 + 62], 2.f);
    EXPECT_EQ(g.id[0], -1);
    EXPECT_TRUE(std::isinf(g.depth[0]));
  }
}

TEST(Rasterizer, DepthOfATiltedPlaneIsPerspectiveCorrect) {
  // The plane z = 1 + x (45 degrees), wide enough to fill the view. Along the ray through pixel
  // u, x = (u - 50) / 100 * z, so z = 1 / (1 - (u - 50) / 100).
  Mesh m;
  m.positions = {{-0.4f, -1.f, 0.6f}, {0.4f, -1.f, 1.4f}, {0.4f, 1.f, 1.4f}, {-0.4f, 1.f, 0.6f}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  GBuffer g(101, 101);
  rasterize(camera(), m, I, O, 0, g);
  for (int u : {30, 50, 70, 75}) {
    const double want = 1.0 / (1.0 - (u - 50) / 100.0);
    EXPECT_NEAR(g.depth[50 * 101 + u], want, 1e-5) << "u " << u;
  }
  // The barycentrics interpolate the surface point: at u = 70 the point is x = 0.25, so the
  // weights of the vertices along x must reproduce it.
  const size_t i = 50 * 101 + 70;
  const auto& t = m.triangles[g.tri[i]];
  const float b1 = g.b1[i], b2 = g.b2[i], b0 = 1 - b1 - b2;
  const Eigen::Vector3f p =
      b0 * m.positions[t[0]] + b1 * m.positions[t[1]] + b2 * m.positions[t[2]];
  EXPECT_NEAR(p.x(), 0.2 * 1.25, 1e-5);
  EXPECT_NEAR(p.z(), 1.25, 1e-5);
}

TEST(Rasterizer, TrianglesCrossingTheNearPlaneAreClipped) {
  // A floor y = 0.5 from z = -1 (behind the camera) to z = 3: only its part in front is drawn;
  // below the horizon at row v, the floor's depth is z = 0.5 * 100 / (v - 50).
  Mesh floor;
  floor.positions = {{-5.f, 0.5f, -1.f}, {5.f, 0.5f, -1.f}, {5.f, 0.5f, 3.f}, {-5.f, 0.5f, 3.f}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  GBuffer g(101, 101);
  rasterize(camera(), floor, I, O, 0, g);
  for (int v : {70, 80, 100}) {
    EXPECT_NEAR(g.depth[v * 101 + 50], 50.0 / (v - 50), 1e-4) << "v " << v;
  }
  // Rows above v = 50 + 50 / 3 (z = 3, the far edge) see nothing.
  EXPECT_EQ(g.id[60 * 101 + 50], -1);
  EXPECT_EQ(g.id[20 * 101 + 50], -1);
}

}  // namespace
}  // namespace pvn3d::synth
