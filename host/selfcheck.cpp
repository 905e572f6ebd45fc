#include "host/selfcheck.h"

#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "runtime/plan.h"

namespace pvn3d {

using namespace kernels;

namespace {

std::vector<float> uniform(size_t n, std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> d(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v)
    x = d(rng);
  return v;
}

}  // namespace

SelfCheckReport run_self_check(Context& ctx) {
  // A two-layer shared MLP with a residual branch and a PReLU, on an odd number of points so
  // the bounds checks are exercised: y = prelu(relu(W2 relu(W1 x + b1) + b2) + x2 * s).
  constexpr int64_t kIn = 19, kHidden = 37, kOut = 11, kPoints = 1003;
  std::mt19937 rng(7);
  const auto x = uniform(kIn * kPoints, rng, 1.0f);
  const auto w1 = uniform(kHidden * kIn, rng, 0.5f), b1 = uniform(kHidden, rng, 0.1f);
  const auto w2 = uniform(kOut * kHidden, rng, 0.5f), b2 = uniform(kOut, rng, 0.1f);
  const auto skip = uniform(kOut * kPoints, rng, 1.0f);
  const auto scale = uniform(kOut, rng, 1.0f);
  const std::vector<float> slope = {0.25f};

  Graph g;
  TensorId xt = g.input("x", f32({kIn, kPoints}));
  TensorId st = g.input("skip", f32({kOut, kPoints}));
  TensorId sc = g.constant("scale", Shape{kOut, 1}, scale);
  TensorId h = add_gemm(g, "mlp1", xt, w1, b1, kHidden, kIn, {.relu = true});
  TensorId o = add_gemm(g, "mlp2", h, w2, b2, kOut, kHidden, {.relu = false});
  TensorId r = add_relu(g, "relu", o);
  TensorId m = add_mul(g, "scale_skip", st, sc);
  TensorId a = add_add(g, "residual", r, m);
  TensorId y = add_prelu(g, "prelu", a, slope);
  g.output("y", y);

  SelfCheckReport report;
  report.nodes = g.num_nodes();
  Plan plan(ctx, std::move(g));
  plan.set_input("x", x);
  plan.set_input("skip", skip);
  const auto t0 = std::chrono::steady_clock::now();
  plan.run();
  report.run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const std::vector<float> got = plan.output("y");

  auto hr = gemm_reference(x, kIn, kPoints, w1, b1, kHidden, true);
  auto orf = gemm_reference(hr, kHidden, kPoints, w2, b2, kOut, false);
  auto rr = relu_reference(orf);
  auto mr =
      binary_reference(BinaryKind::kMul, false, Shape{kOut, kPoints}, skip, Shape{kOut, 1}, scale);
  auto ar =
      binary_reference(BinaryKind::kAdd, false, Shape{kOut, kPoints}, rr, Shape{kOut, kPoints}, mr);
  auto want = prelu_reference(Shape{kOut, kPoints}, ar, slope);

  size_t bad = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    const double err = std::fabs(static_cast<double>(got[i]) - want[i]);
    report.max_abs_error = std::max(report.max_abs_error, std::isnan(got[i]) ? INFINITY : err);
    if (!(err <= 1e-3 || err <= 1e-3 * std::fabs(want[i]))) ++bad;
  }
  report.passed = bad == 0;
  report.dispatches = plan.dispatch_count();
  report.barriers = plan.barrier_count();
  report.planned_bytes = plan.memory().planned_bytes;
  report.naive_bytes = plan.memory().naive_bytes;
  std::ostringstream d;
  d << "y " << Shape{kOut, kPoints}.str() << ": " << want.size() - bad << "/" << want.size()
    << " values within 1e-3 of the CPU reference, max abs error " << report.max_abs_error;
  report.details = d.str();
  return report;
}

}  // namespace pvn3d
