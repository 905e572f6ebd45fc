// Even resampling for BOP's models_eval (host/mesh/resample.h): no repeated vertices, vertices
// that cover the surface evenly (a vertex mean equals the area mean), the same silhouette.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "host/mesh/resample.h"
#include "host/synth/objects.h"
#include "host/synth/rasterizer.h"
#include "host/synth/shapes.h"

namespace pvn3d {
namespace {

double min_vertex_distance(const Mesh& m) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < m.positions.size(); ++i)
    for (size_t j = i + 1; j < m.positions.size(); ++j)
      best = std::min(best, static_cast<double>((m.positions[i] - m.positions[j]).norm()));
  return best;
}

// Points drawn uniformly on the surface (area-weighted triangles, uniform barycentrics).
std::vector<Eigen::Vector3d> surface_samples(const Mesh& m, size_t count, unsigned seed) {
  std::vector<double> cumulative;
  double total = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.positions[t[0]].cast<double>();
    total +=
        0.5 *
        (m.positions[t[1]].cast<double>() - a).cross(m.positions[t[2]].cast<double>() - a).norm();
    cumulative.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> out;
  for (size_t k = 0; k < count; ++k) {
    const size_t ti =
        std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin();
    const auto& t = m.triangles[std::min(ti, m.triangles.size() - 1)];
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
    out.push_back(m.positions[t[0]].cast<double>() +
                  r1 * (m.positions[t[1]] - m.positions[t[0]]).cast<double>() +
                  r2 * (m.positions[t[2]] - m.positions[t[0]]).cast<double>());
  }
  return out;
}

// The relative difference between the vertex mean and the surface (area) mean of |p - c|, the
// quantity a mean-based pose error (ADD of a rotation about c) weights.
double vertex_weighting_error(const Mesh& vertices_of, const Mesh& surface_of) {
  const Eigen::Vector3d c = mesh_bounds(surface_of).center();
  double vertex_mean = 0;
  for (const auto& p : vertices_of.positions)
    vertex_mean += (p.cast<double>() - c).norm();
  vertex_mean /= static_cast<double>(vertices_of.positions.size());
  double area_mean = 0;
  const auto samples = surface_samples(surface_of, 200000, 5);
  for (const auto& p : samples)
    area_mean += (p - c).norm();
  area_mean /= static_cast<double>(samples.size());
  return std::abs(vertex_mean - area_mean) / area_mean;
}

// Pixels covered by the posed mesh at 160 x 120.
std::vector<uint8_t> silhouette(const Mesh& m, const Eigen::Matrix3f& R) {
  synth::PinholeCamera cam = synth::ycb_k1_camera(160, 120);
  std::vector<uint8_t> mask(160 * 120, 0);
  synth::rasterize_coverage(cam, m, R, Eigen::Vector3f(0, 0, 0.45f), mask);
  return mask;
}

double silhouette_iou(const Mesh& a, const Mesh& b, const Eigen::Matrix3f& R) {
  const auto ma = silhouette(a, R), mb = silhouette(b, R);
  size_t inter = 0, uni = 0;
  for (size_t i = 0; i < ma.size(); ++i) {
    inter += ma[i] && mb[i];
    uni += ma[i] || mb[i];
  }
  return uni ? static_cast<double>(inter) / uni : 1.0;
}

TEST(Resample, WeldingMergesTheCreaseCopiesOfABox) {
  // make_box repeats every vertex on an edge once per face: a 2 x 2 x 2 grid per face has
  // 6 x 9 = 54 vertices, of which the cube's 26 distinct lattice points remain.
  const Mesh box = synth::make_box({1.f, 1.f, 1.f}, 0.5f);
  ASSERT_EQ(box.positions.size(), 54u);
  const Mesh w = weld_vertices(box, 1e-4f);
  EXPECT_EQ(w.positions.size(), 26u);
  EXPECT_EQ(w.triangles.size(), box.triangles.size());
  EXPECT_GT(min_vertex_distance(w), 0.49);
}

TEST(Resample, BoxVerticesAreUniqueEvenAndCoverTheSurface) {
  const synth::SynthObject box = synth::make_procedural_object("box");
  const float spacing = 0.004f;
  const Mesh r = resample_evenly(box.mesh, spacing);
  // The modelling mesh repeats its crease vertices (what the toolkit's users found).
  EXPECT_EQ(min_vertex_distance(box.mesh), 0.0);
  // No two resampled vertices closer than the spacing (all faces of a box meet at 90 degrees).
  EXPECT_GE(min_vertex_distance(r), spacing * 0.999);
  // Every surface point lies within spacing + spacing / 2 of a vertex (a refined vertex is within
  // the spacing of a seed, a surface point within half the refined edge length of one).
  double worst = 0;
  for (const auto& p : surface_samples(box.mesh, 3000, 3)) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& v : r.positions)
      best = std::min(best, (v.cast<double>() - p).norm());
    worst = std::max(worst, best);
  }
  EXPECT_LE(worst, spacing * 1.5);
  // The vertex mean of |p - c| is the area mean; the crease copies pull the original off it.
  const double resampled = vertex_weighting_error(r, box.mesh);
  const double original = vertex_weighting_error(box.mesh, box.mesh);
  EXPECT_LT(resampled, 0.004);
  EXPECT_GT(original, 2 * resampled);
  EXPECT_EQ(r.colors.size(), r.positions.size());
  EXPECT_EQ(r.normals.size(), r.positions.size());
}

TEST(Resample, LatheAndThinWalledObjectsKeepTheirSilhouette) {
  // The can has poles where its lathe rings crowd together; the mug has a 5 mm wall (thinner
  // than twice the spacing, whose two sides must not merge) and a handle that is another part.
  for (const char* name : {"can", "mug", "clamp"}) {
    const synth::SynthObject o = synth::make_procedural_object(name);
    const Mesh r = resample_evenly(o.mesh, 0.003f);
    const double resampled = vertex_weighting_error(r, o.mesh);
    const double original = vertex_weighting_error(o.mesh, o.mesh);
    std::printf("%s: vertex-mean error %.4f resampled, %.4f original\n", name, resampled, original);
    EXPECT_LT(resampled, 0.02) << name;
    EXPECT_LT(resampled, original / 1.5) << name;  // measured: can 9x, mug 1.6x, clamp 2.5x
    for (const Eigen::Vector3f& axis : {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0.3f, 1, 0.2f)}) {
      for (float angle : {0.4f, 1.3f, 2.5f}) {
        const Eigen::Matrix3f R = Eigen::AngleAxisf(angle, axis.normalized()).toRotationMatrix();
        EXPECT_GT(silhouette_iou(o.mesh, r, R), 0.97) << name << " angle " << angle;
      }
    }
  }
}

TEST(Resample, RefusesBadSpacingAndEmptyMeshes) {
  const Mesh box = synth::make_box({0.1f, 0.1f, 0.1f}, 0.05f);
  EXPECT_THROW(resample_evenly(box, 0.f), std::invalid_argument);
  EXPECT_THROW(resample_evenly(box, -1.f), std::invalid_argument);
  EXPECT_THROW(resample_evenly(box, std::nanf("")), std::invalid_argument);
  EXPECT_THROW(resample_evenly(box, 1e-7f), std::invalid_argument);  // billions of vertices
  EXPECT_THROW(resample_evenly(Mesh{}, 0.01f), std::invalid_argument);
  EXPECT_THROW(weld_vertices(box, 0.f), std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d
