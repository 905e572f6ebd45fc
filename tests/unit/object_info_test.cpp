// object-info's geometry on meshes whose answers are known by hand.
#include "host/object_info.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace pvn3d {
namespace {

TEST(ObjectInfo, FarthestPointSamplingOnALine) {
  // Vertices at x = 0, 1, ..., 10. The bbox centre is 5; 0 and 10 tie as farthest from it and
  // the lower index wins: 0. Then 10 (distance 10), 5 (5), then the points at distance 2 from
  // {0, 5, 10} in index order: 2, 7, then distance 1: 1, 3, 4.
  Mesh m;
  for (int i = 0; i <= 10; ++i)
    m.positions.emplace_back(static_cast<float>(i), 0.f, 0.f);
  const ObjectGeometry g = object_geometry(m, 1.0);
  std::vector<double> xs;
  for (const auto& k : g.keypoints)
    xs.push_back(k.x());
  EXPECT_EQ(xs, (std::vector<double>{0, 10, 5, 2, 7, 1, 3, 4}));
}

TEST(ObjectInfo, BoxCornersCentreRadiusDiameterInMetres) {
  // A 20 x 40 x 60 mm box whose centre is at (10, 0, -5) mm, read as millimetres.
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.positions.emplace_back((i & 4) ? 20.f : 0.f, (i & 2) ? 20.f : -20.f, (i & 1) ? 25.f : -35.f);
  }
  m.positions.emplace_back(10.f, 0.f, -5.f);  // an inner vertex changes nothing
  const ObjectGeometry g = object_geometry(m, 0.001);
  EXPECT_NEAR(g.center.x(), 0.010, 1e-12);
  EXPECT_NEAR(g.center.y(), 0.0, 1e-12);
  EXPECT_NEAR(g.center.z(), -0.005, 1e-12);
  // Half the diagonal of 20 x 40 x 60 mm; the diameter is the full diagonal for a box.
  const double diag = std::sqrt(0.02 * 0.02 + 0.04 * 0.04 + 0.06 * 0.06);
  EXPECT_NEAR(g.radius, diag / 2, 1e-12);
  EXPECT_NEAR(g.diameter, diag, 1e-7);
  EXPECT_NEAR(g.corners[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(g.corners[0].y(), -0.02, 1e-12);
  EXPECT_NEAR(g.corners[0].z(), -0.035, 1e-12);
  EXPECT_NEAR(g.corners[1].z(), 0.025, 1e-12);  // z fastest
  EXPECT_NEAR(g.corners[4].x(), 0.02, 1e-12);   // x slowest
  // In millimetre units (exact integers) all 8 box vertices are equally far from the centre:
  // the first is picked first, its opposite corner second.
  const ObjectGeometry mm = object_geometry(m, 1.0);
  ASSERT_EQ(mm.keypoints.size(), 8u);
  EXPECT_EQ(mm.keypoints[0], mm.corners[0]);
  EXPECT_EQ(mm.keypoints[1], mm.corners[7]);
}

TEST(ObjectInfo, JsonHasTheModelFileFields) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const auto j = object_entry_json(object_geometry(m, 1.0), "cube", true);
  EXPECT_EQ(j["name"], "cube");
  EXPECT_EQ(j["keypoints"].size(), 8u);
  EXPECT_EQ(j["keypoints"][0].size(), 3u);
  EXPECT_EQ(j["corners"].size(), 8u);
  EXPECT_EQ(j["center"].size(), 3u);
  EXPECT_TRUE(j["symmetric"].get<bool>());
  EXPECT_NEAR(j["radius"].get<double>(), std::sqrt(3.0) / 2, 1e-12);
}

TEST(ObjectInfo, TooFewVertices) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(object_geometry(m, 1.0), std::invalid_argument);
}

TEST(ObjectInfo, SurfaceSamplesLieOnTheSurfaceWithOutwardNormals) {
  // A 2 x 4 x 6 box (area 2 (8 + 12 + 24) = 88) in millimetres, faces counter-clockwise from
  // outside.
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back((i & 1) ? 1.f : -1.f, (i & 2) ? 2.f : -2.f, (i & 4) ? 3.f : -3.f);
  const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  const SurfaceSamples s = surface_samples(m, 0.001, 300);
  ASSERT_EQ(s.points.size(), 300u);
  ASSERT_EQ(s.normals.size(), 300u);
  EXPECT_NEAR(s.area, 88e-6, 1e-12);
  const double half[3] = {0.001, 0.002, 0.003};
  int per_axis[3] = {0, 0, 0};
  for (size_t i = 0; i < s.points.size(); ++i) {
    const auto& p = s.points[i];
    const auto& n = s.normals[i];
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    // On a face: one coordinate at +-half, the normal along that axis, pointing out.
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(p[a]) - half[a]) < 1e-9 && std::abs(std::abs(n[a]) - 1) < 1e-9)
        axis = a;
    ASSERT_GE(axis, 0) << "sample " << i << " is on no face with its normal";
    EXPECT_GT(p[axis] * n[axis], 0) << "sample " << i << " points inward";
    ++per_axis[axis];
    for (int a = 0; a < 3; ++a)
      EXPECT_LE(std::abs(p[a]), half[a] + 1e-9);
  }
  // Spread by area: the faces normal to z hold 2 x 8 of 88 = 18 % of the area, those normal to
  // x 2 x 24 / 88 = 55 %. Farthest-point sampling spreads evenly, so within 10 points of 300.
  EXPECT_NEAR(per_axis[0], 300 * 48 / 88.0, 15);
  EXPECT_NEAR(per_axis[2], 300 * 16 / 88.0, 15);
  // The same mesh gives the same samples.
  EXPECT_EQ(surface_samples(m, 0.001, 300).points, s.points);
  EXPECT_THROW(surface_samples(m, 0.001, 0), std::invalid_argument);
  EXPECT_THROW(surface_samples(Mesh{}, 0.001, 10), std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d
