// The pose confidence (host/estimator/pose_confidence.h) against depth images rendered here by
// ray casting a box, with expected counts worked out by hand.
#include "host/estimator/pose_confidence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "host/object_info.h"

namespace pvn3d {
namespace {

constexpr int kW = 160, kH = 120;
constexpr float kF = 260, kCx = 80, kCy = 60;
constexpr double kHalf[3] = {0.05, 0.04, 0.03};  // a 10 x 8 x 6 cm box

// A closed box mesh with outward (counter-clockwise) faces.
Mesh box_mesh() {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back((i & 1) ? kHalf[0] : -kHalf[0], (i & 2) ? kHalf[1] : -kHalf[1],
                             (i & 4) ? kHalf[2] : -kHalf[2]);
  // Each face as a quad a b c d, counter-clockwise seen from outside.
  const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

ObjectInfo box_object() {
  const ObjectGeometry g = object_geometry(box_mesh(), 1.0, 8, 512);
  ObjectInfo o;
  o.name = "box";
  o.diameter = static_cast<float>(g.diameter);
  for (size_t i = 0; i < g.surface.points.size(); ++i) {
    const auto& p = g.surface.points[i];
    const auto& n = g.surface.normals[i];
    o.surface_points.push_back(
        {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
    o.surface_normals.push_back(
        {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())});
  }
  o.surface_area = static_cast<float>(g.surface.area);
  return o;
}

// Depth (metres, 0: none) of a scene holding a wall at `wall_z` metres (0: none) and, unless
// box_z <= 0, the axis-aligned box centred at (0, 0, box_z).
std::vector<float> render(double wall_z, double box_z) {
  std::vector<float> d(static_cast<size_t>(kW) * kH, 0.0f);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const double rx = (u - kCx) / kF, ry = (v - kCy) / kF;  // ray (rx, ry, 1)
      double z = wall_z > 0 ? wall_z : std::numeric_limits<double>::infinity();
      if (box_z > 0) {
        // Slab test: the ray hits the box front face z = box_z - half_z within its x and y extent
        // (a box straight ahead shows its front face and, off-axis, a side: the nearest hit).
        double t0 = 0, t1 = std::numeric_limits<double>::infinity();
        const double dir[3] = {rx, ry, 1}, lo[3] = {-kHalf[0], -kHalf[1], box_z - kHalf[2]},
                     hi[3] = {kHalf[0], kHalf[1], box_z + kHalf[2]};
        for (int a = 0; a < 3; ++a) {
          const double ta = lo[a] / dir[a], tb = hi[a] / dir[a];
          t0 = std::max(t0, std::min(ta, tb));
          t1 = std::min(t1, std::max(ta, tb));
        }
        if (t0 <= t1) z = std::min(z, t0);
      }
      if (std::isfinite(z)) d[static_cast<size_t>(v) * kW + u] = static_cast<float>(z);
    }
  return d;
}

pose::RigidTransform at(double z) {
  pose::RigidTransform t;
  t.translation = {0, 0, z};
  return t;
}

PoseConfidence confidence(const ObjectInfo& o, const pose::RigidTransform& pose,
                          const std::vector<float>& depth, std::span<const float> points_xyzw,
                          int points = 200, int inliers = 200, double fit_rmse = 0) {
  const int valid =
      static_cast<int>(std::count_if(depth.begin(), depth.end(), [](float x) { return x > 0; }));
  return pose_confidence(o, pose, {points, inliers, fit_rmse, 1024, valid, points_xyzw},
                         {kW, kH, depth, kF, kF, kCx, kCy});
}

// Back-projects every pixel of `depth` whose depth is below `max_z` metres (x y z w rows).
std::vector<float> cloud(const std::vector<float>& depth, double max_z) {
  std::vector<float> xyzw;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const double z = depth[static_cast<size_t>(v) * kW + u];
      if (z <= 0 || z >= max_z) continue;
      xyzw.insert(xyzw.end(), {static_cast<float>((u - kCx) / kF * z),
                               static_cast<float>((v - kCy) / kF * z), static_cast<float>(z), 1.f});
    }
  return xyzw;
}

// Seen straight on, the box shows (about) its 10 x 8 cm front face, 0.77 m away: 0.008 m^2 x
// 260^2 / 0.77^2 = 912 pixels, of which 1024 of 19200 are sampled.
const double kFrontPoints = 0.1 * 0.08 * kF * kF / (0.77 * 0.77) * 1024.0 / (kW * kH);

TEST(PoseConfidence, TheRightPoseAgreesWithItsOwnDepthAndPoints) {
  const ObjectInfo box = box_object();
  const auto depth = render(1.0, 0.8);
  const std::vector<float> own = cloud(depth, 0.9);
  const PoseConfidence c = confidence(box, at(0.8), depth, own);
  EXPECT_TRUE(c.surface_checked);
  EXPECT_GT(c.surface_agreeing, 30);
  // Samples on the silhouette's edge may round to a pixel that sees the wall behind.
  EXPECT_LE(c.surface_contradicted, c.surface_agreeing / 10);
  EXPECT_GE(c.features[kSurface], 0.9);
  EXPECT_GT(c.features[kVisibleShare], 0.9);  // a side seen at a grazing angle may fall behind
  EXPECT_EQ(c.features[kVotes], 1.0);
  EXPECT_EQ(c.features[kFitRelative], 0.0);
  EXPECT_EQ(c.points_checked, static_cast<int>(own.size() / 4));
  EXPECT_GE(c.features[kPointsExplained], 0.97);
  // The front face's samples and a sliver of the sides; 15 % slack for the sampling.
  EXPECT_NEAR(c.expected_points, kFrontPoints, 0.15 * kFrontPoints);
  EXPECT_NEAR(c.features[kLogSupport], std::log(200 / c.expected_points), 1e-12);
  EXPECT_NEAR(c.features[kLogPoints], std::log(200.0), 1e-12);
  // The logistic model of the features.
  double z = kConfidenceBias;
  for (size_t i = 0; i < c.features.size(); ++i)
    z += kConfidenceWeights[i] * c.features[i];
  EXPECT_NEAR(c.confidence, 1 / (1 + std::exp(-z)), 1e-12);
}

TEST(PoseConfidence, APoseOfAWallHasNoSurfaceEvidence) {
  const ObjectInfo box = box_object();
  const auto wall = render(1.0, 0);
  // In front of the wall: the camera saw through the box's place to the wall.
  const PoseConfidence front = confidence(box, at(0.8), wall, {});
  EXPECT_GT(front.surface_contradicted, 30);
  EXPECT_EQ(front.surface_agreeing, 0);
  EXPECT_EQ(front.features[kSurface], 0.0);
  // Behind the wall: nothing of it can be seen.
  const PoseConfidence behind = confidence(box, at(1.2), wall, {});
  EXPECT_GT(behind.surface_occluded, 30);
  EXPECT_EQ(behind.features[kVisibleShare], 0.0);
  EXPECT_EQ(behind.features[kSurface], 0.0);
  // Either is far less trusted than the right pose with its own points.
  const auto depth = render(1.0, 0.8);
  const double right = confidence(box, at(0.8), depth, cloud(depth, 0.9)).confidence;
  EXPECT_LT(front.confidence, right / 4);
  EXPECT_LT(behind.confidence, right / 4);
}

TEST(PoseConfidence, PartlyOccludedRightPoseKeepsItsSurfaceAgreement) {
  const ObjectInfo box = box_object();
  // A slab 20 cm nearer hides the left half of the image.
  auto depth = render(1.0, 0.8);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < 80; ++u)
      depth[static_cast<size_t>(v) * kW + u] = 0.6f;
  const PoseConfidence c = confidence(box, at(0.8), depth, {});
  EXPECT_GT(c.surface_occluded, 10);
  EXPECT_GE(c.features[kSurface], 0.9);  // edge samples may round onto the wall behind
  EXPECT_NEAR(c.features[kVisibleShare], 0.5, 0.1);
  // Only about half the front face is visible: about half the points are expected.
  EXPECT_NEAR(c.expected_points, kFrontPoints / 2, 0.2 * kFrontPoints);
}

TEST(PoseConfidence, PointsExplainedIsTheShareOfPointsNearThePosedSurface) {
  const ObjectInfo box = box_object();
  const auto depth = render(1.0, 0.8);
  const std::vector<float> own = cloud(depth, 0.9);
  ASSERT_GT(own.size(), 4u * 100);
  // Moved 4 cm sideways, the model explains only the points it still overlaps: the front face
  // is 10 cm wide, so about 6 cm of it (plus the tolerance and sample spacing, under 3 cm).
  pose::RigidTransform moved = at(0.8);
  moved.translation.x() = 0.04;
  const PoseConfidence off = confidence(box, moved, depth, own);
  EXPECT_LT(off.features[kPointsExplained], 0.9);
  EXPECT_GT(off.features[kPointsExplained], 0.5);
  // A 30 x 30 cm patch of a wall at 1 m, posed as a box whose front face lies on the wall: the
  // 10 x 8 cm face, grown by at most 3 cm each way, explains at most 16 x 14 of 30 x 30 cm.
  std::vector<float> wall;
  for (int i = -15; i <= 15; ++i)
    for (int j = -15; j <= 15; ++j)
      wall.insert(wall.end(), {i * 0.01f, j * 0.01f, 1.f, 1.f});
  const PoseConfidence flat = confidence(box, at(1.03), render(1.0, 0), wall);
  EXPECT_EQ(flat.features[kSurface], 1.0);  // the depth alone cannot tell: the face is flush
  EXPECT_LT(flat.features[kPointsExplained], 0.16 * 0.14 / 0.09 + 0.02);
  EXPECT_GT(flat.features[kPointsExplained], 0.1 * 0.08 / 0.09 - 0.02);
}

TEST(PoseConfidence, FeaturesFollowTheirEvidence) {
  const ObjectInfo box = box_object();
  const auto depth = render(1.0, 0.8);
  EXPECT_DOUBLE_EQ(confidence(box, at(0.8), depth, {}, 200, 100).features[kVotes], 0.5);
  const double d = 2 * std::sqrt(kHalf[0] * kHalf[0] + kHalf[1] * kHalf[1] + kHalf[2] * kHalf[2]);
  EXPECT_NEAR(confidence(box, at(0.8), depth, {}, 200, 200, 0.01).features[kFitRelative], 0.01 / d,
              1e-6);
  // Support is clamped to [1/20, 20] of the expected points.
  const PoseConfidence many = confidence(box, at(0.8), depth, {}, 100000, 100000);
  EXPECT_NEAR(many.features[kLogSupport], std::log(20.0), 1e-12);
  EXPECT_NEAR(many.features[kLogSupportSquared], std::log(20.0) * std::log(20.0), 1e-12);
  // No points, or no finite residual: no confidence.
  EXPECT_EQ(confidence(box, at(0.8), depth, {}, 0, 0).confidence, 0.0);
  EXPECT_EQ(confidence(box, at(0.8), depth, {}, 200, 200, std::nan("")).confidence, 0.0);
}

TEST(PoseConfidence, WithoutSurfaceSamplesOnlyVotesAndFitCount) {
  ObjectInfo box = box_object();
  box.surface_points.clear();
  box.surface_normals.clear();
  const auto wall = render(1.0, 0);
  EXPECT_FALSE(confidence(box, at(0.8), wall, {}, 200, 150).surface_checked);
  EXPECT_DOUBLE_EQ(confidence(box, at(0.8), wall, {}, 200, 150).confidence, 0.75);
  // A residual of 0.05 x diameter halves it.
  EXPECT_NEAR(confidence(box, at(0.8), wall, {}, 200, 200, 0.05 * box.diameter).confidence, 0.5,
              1e-9);
}

TEST(PoseConfidence, AnInconsistentDepthFrameIsRefused) {
  const ObjectInfo box = box_object();
  const std::vector<float> small(100, 1.0f);
  EXPECT_THROW(pose_confidence(box, at(0.8), {200, 200, 0, 1024, 100, {}},
                               {kW, kH, small, kF, kF, kCx, kCy}),
               std::invalid_argument);
  const auto depth = render(1.0, 0.8);
  EXPECT_THROW(
      pose_confidence(box, at(0.8), {200, 200, 0, 1024, 100, {}}, {kW, kH, depth, 0, kF, kCx, kCy}),
      std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d
