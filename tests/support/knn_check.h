// Runs knn_normals on a point image and checks it against the exact reference
// (tests/support/knn_reference.h), for the knn_normals conformance and slow cases.
//
// A normal passes when every component is within 1e-3 of the reference's. Two kinds of point get
// the check that fits what the normal means there instead, and the line printed for the case
// counts them:
//   - silhouettes (the normal perpendicular to the viewing ray, |n . p| < 1e-3 |p|): the sign,
//     hence the orientation toward the camera, is decided by rounding (PCL's is no better); the
//     normal must match up to its sign;
//   - ill-conditioned neighbourhoods (a thin pole, a line of flying pixels: the two smallest
//     eigenvalues of the covariance nearly equal): any unit vector of that eigenspace is the
//     normal, and float and double solvers pick different ones. There the normal n must be a
//     smallest eigenvector to float precision, n^T C n - lambda_min <= 1e-5 lambda_max (C the
//     reference neighbours' covariance in double), and face the camera (n . p <= 0).
// Everything else fails the case, as does any search the op reports as not proven exact.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kernels/knn_normals.h"
#include "runtime/plan.h"
#include "tests/support/knn_reference.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {

struct KnnRun {
  std::vector<float> normals;  // [3, Q]
  std::vector<int32_t> stats;  // [4]
};

inline KnnRun run_knn_normals(Context& ctx, std::span<const float> xyz, int64_t h, int64_t w,
                              const std::vector<int32_t>& queries,
                              const kernels::KnnNormalsOptions& opt) {
  Graph g;
  const int64_t q = static_cast<int64_t>(queries.size());
  auto n = kernels::add_knn_normals(g, "normals", g.input("xyz", f32({3, h, w})),
                                    g.input("queries", i32({q})), opt);
  g.output("normals", n.normals);
  g.output("stats", n.stats);
  Plan plan(ctx, g);
  plan.set_input("xyz", xyz);
  plan.set_input("queries", queries);
  plan.run();
  return {plan.output("normals"), output_i32(plan, "stats")};
}

struct KnnCheck {
  int64_t queries = 0, exact = 0, silhouettes = 0, ill_conditioned = 0, wrong = 0;
  int64_t first_wrong = -1;
  double worst_degrees = 0;  // among the wrong ones
};

inline KnnCheck check_knn_normals(std::span<const float> xyz, int64_t h, int64_t w,
                                  const std::vector<int32_t>& queries,
                                  const kernels::KnnNormalsOptions& opt,
                                  const std::vector<float>& got, const ExactNormals& want) {
  const int64_t pixels = h * w, nq = static_cast<int64_t>(queries.size());
  KnnCheck r;
  r.queries = nq;
  for (int64_t i = 0; i < nq; ++i) {
    const int64_t q = queries[i];
    Eigen::Vector3d g, t, p(xyz[q], xyz[pixels + q], xyz[2 * pixels + q]);
    for (int c = 0; c < 3; ++c) {
      g[c] = got[c * nq + i];
      t[c] = want.normals[c * nq + i];
    }
    auto close = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return (a - b).cwiseAbs().maxCoeff() <= 1e-3;
    };
    if (close(g, t)) {
      ++r.exact;
      continue;
    }
    const bool silhouette = p.norm() > 0 && std::fabs(t.dot(p)) < 1e-3 * p.norm();
    if (silhouette && close(-g, t)) {
      ++r.silhouettes;
      continue;
    }
    const auto& nb = want.neighbours[i];
    bool ill = false;
    if (nb.size() >= 3 && std::fabs(g.norm() - 1) < 1e-3) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int64_t k : nb)
        mean += Eigen::Vector3d(xyz[k], xyz[pixels + k], xyz[2 * pixels + k]);
      mean /= static_cast<double>(nb.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int64_t k : nb) {
        const Eigen::Vector3d d =
            Eigen::Vector3d(xyz[k], xyz[pixels + k], xyz[2 * pixels + k]) - mean;
        cov += d * d.transpose();
      }
      cov /= static_cast<double>(nb.size());
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      const Eigen::Vector3d lambda = eig.eigenvalues();
      const Eigen::Vector3d n = g.normalized();
      ill = n.dot(cov * n) - lambda[0] <= 1e-5 * lambda[2] && (n.dot(p) <= 0 || silhouette);
    }
    if (ill) {
      ++r.ill_conditioned;
      continue;
    }
    if (r.wrong++ == 0) r.first_wrong = i;
    const double cosine = g.norm() > 0 && t.norm() > 0 ? g.dot(t) / (g.norm() * t.norm()) : -1;
    r.worst_degrees =
        std::max(r.worst_degrees, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / M_PI);
  }
  (void)opt;
  return r;
}

// Runs, checks and prints one line for the case.
inline void expect_knn_normals_exact(Context& ctx, const std::string& label,
                                     std::span<const float> xyz, int64_t h, int64_t w,
                                     const std::vector<int32_t>& queries,
                                     const kernels::KnnNormalsOptions& opt) {
  const KnnRun run = run_knn_normals(ctx, xyz, h, w, queries, opt);
  const ExactNormals want = knn_normals_exact(xyz, queries, h, w, opt);
  const KnnCheck c = check_knn_normals(xyz, h, w, queries, opt, run.normals, want);
  std::printf(
      "[knn_normals] %-44s Q=%lld exact=%lld silhouette=%lld ill-conditioned=%lld wrong=%lld "
      "(worst %.1f deg) unproven=%d longest=%d resumed=%d passes=%d %s\n",
      label.c_str(), static_cast<long long>(c.queries), static_cast<long long>(c.exact),
      static_cast<long long>(c.silhouettes), static_cast<long long>(c.ill_conditioned),
      static_cast<long long>(c.wrong), c.worst_degrees, run.stats[0], run.stats[1], run.stats[2],
      run.stats[3], c.wrong == 0 && run.stats[0] == 0 ? "PASS" : "FAIL");
  EXPECT_EQ(c.wrong, 0) << label << ": first wrong normal at query " << c.first_wrong << " (pixel "
                        << (c.first_wrong >= 0 ? queries[c.first_wrong] : -1) << ")";
  EXPECT_EQ(run.stats[0], 0) << label << ": searches not proven exact";
}

}  // namespace pvn3d::test
