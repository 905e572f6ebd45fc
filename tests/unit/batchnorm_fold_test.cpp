#include "kernels/batchnorm_fold.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tests/support/random.h"

namespace pvn3d {
namespace {

TEST(BatchNormFold, FoldedConvEqualsConvThenBatchNorm) {
  // A 1x1 conv with 5 outputs over 7 inputs, applied to 3 points, then BN in inference mode.
  const size_t cout = 5, cin = 7, n = 3;
  auto w = test::random_uniform(cout * cin, "bnw");
  auto b = test::random_uniform(cout, "bnb");
  auto x = test::random_uniform(cin * n, "bnx");
  auto gamma = test::random_uniform(cout, "g", 0.5f, 1.5f);
  auto beta = test::random_uniform(cout, "be");
  auto mean = test::random_uniform(cout, "m");
  auto var = test::random_uniform(cout, "v", 0.1f, 2.0f);

  std::vector<float> wf = w, bf = b;
  kernels::fold_batchnorm(wf, bf, {gamma, beta, mean, var, 1e-5f}, "conv");
  for (size_t o = 0; o < cout; ++o) {
    for (size_t j = 0; j < n; ++j) {
      double conv = b[o], folded = bf[o];
      for (size_t i = 0; i < cin; ++i) {
        conv += static_cast<double>(w[o * cin + i]) * x[i * n + j];
        folded += static_cast<double>(wf[o * cin + i]) * x[i * n + j];
      }
      const double bn = (conv - mean[o]) / std::sqrt(var[o] + 1e-5) * gamma[o] + beta[o];
      EXPECT_NEAR(folded, bn, 1e-5) << "channel " << o << " point " << j;
    }
  }
}

TEST(BatchNormFold, CreatesTheBiasOfABiaslessConv) {
  std::vector<float> w = {2.0f, 4.0f}, b;
  std::vector<float> gamma = {3.0f}, beta = {1.0f}, mean = {0.5f}, var = {4.0f - 1e-5f};
  kernels::fold_batchnorm(w, b, {gamma, beta, mean, var, 1e-5f}, "conv");
  // scale = 3 / 2 = 1.5; w = {3, 6}; b = 1.5 * (0 - 0.5) + 1 = 0.25
  EXPECT_NEAR(w[0], 3.0f, 1e-5);
  EXPECT_NEAR(w[1], 6.0f, 1e-5);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_NEAR(b[0], 0.25f, 1e-5);
}

TEST(BatchNormFold, RejectsMismatchedSizesAndBadVariance) {
  std::vector<float> w(6), b;
  std::vector<float> two = {1, 1}, three = {1, 1, 1}, negative = {1, -2};
  try {
    kernels::fold_batchnorm(w, b, {two, two, three, two}, "layer1.0.bn1");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("layer1.0.bn1: BatchNorm running_mean"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(kernels::fold_batchnorm(w, b, {two, two, two, negative}, "bn"),
               std::invalid_argument);
  std::vector<float> nan_var = {1, NAN};
  EXPECT_THROW(kernels::fold_batchnorm(w, b, {two, two, two, nan_var}, "bn"),
               std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d
