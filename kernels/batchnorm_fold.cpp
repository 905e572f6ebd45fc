#include "kernels/batchnorm_fold.h"

#include <cmath>
#include <stdexcept>

namespace pvn3d::kernels {

void fold_batchnorm(std::vector<float>& w, std::vector<float>& b, const BatchNormParams& bn,
                    const std::string& name) {
  const size_t c = bn.gamma.size();
  auto check = [&](std::span<const float> s, const char* what) {
    if (s.size() != c)
      throw std::invalid_argument(name + ": BatchNorm " + what + " has " +
                                  std::to_string(s.size()) + " values, gamma has " +
                                  std::to_string(c));
  };
  check(bn.beta, "beta");
  check(bn.mean, "running_mean");
  check(bn.var, "running_var");
  if (c == 0 || w.size() % c != 0)
    throw std::invalid_argument(name + ": a weight of " + std::to_string(w.size()) +
                                " values does not split into " + std::to_string(c) + " channels");
  if (b.empty()) b.assign(c, 0.0f);
  if (b.size() != c)
    throw std::invalid_argument(name + ": the bias has " + std::to_string(b.size()) +
                                " values for " + std::to_string(c) + " channels");
  const size_t per = w.size() / c;
  for (size_t o = 0; o < c; ++o) {
    const double var = bn.var[o];
    if (!std::isfinite(var) || var + bn.eps <= 0)
      throw std::invalid_argument(name + ": running_var[" + std::to_string(o) +
                                  "] = " + std::to_string(var) + " is not a valid variance");
    const double scale = bn.gamma[o] / std::sqrt(var + bn.eps);
    for (size_t i = 0; i < per; ++i)
      w[o * per + i] = static_cast<float>(w[o * per + i] * scale);
    b[o] = static_cast<float>(scale * (b[o] - bn.mean[o]) + bn.beta[o]);
  }
}

}  // namespace pvn3d::kernels
