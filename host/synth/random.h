// The random numbers of the synthetic generator. std::mt19937 and std::seed_seq are specified
// exactly by the standard; the std:: distributions are not (libstdc++ and libc++ give different
// values), so the distributions are written out here. The same seed then gives the same dataset
// on any toolchain, up to the last bit of std::log / std::cos in the normal draws.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace pvn3d::synth {

class Rng {
 public:
  // One independent stream per (seed, stream): frame i of a dataset uses stream i, so frames can
  // be generated in any order, on any number of threads, with the same result.
  Rng(uint64_t seed, uint64_t stream) {
    std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                      static_cast<uint32_t>(stream), static_cast<uint32_t>(stream >> 32)};
    engine_.seed(seq);
  }
  // [0, 1) with 53 random bits.
  double uniform() {
    const uint64_t a = engine_() >> 5, b = engine_() >> 6;
    return (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) *
           (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // An integer in [lo, hi].
  int uniform_int(int lo, int hi) {
    const int v = lo + static_cast<int>(uniform() * (hi - lo + 1));
    return v > hi ? hi : v;
  }
  // Standard normal by Box-Muller; each pair of uniforms gives two values, used in turn.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1)), a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace pvn3d::synth
