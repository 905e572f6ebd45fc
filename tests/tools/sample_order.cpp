// Writes kernels::random_sample_order(PIXELS, SEED), the permutation the C++ preprocessing draws
// its point sample from, as little-endian int32 to OUT, so tools/eval_reference.py can sample the
// very pixels the device samples (std::uniform_int_distribution is the standard library's own
// algorithm, not something to re-derive in Python).
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "kernels/sample_points.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: pvn3d_sample_order PIXELS SEED OUT\n";
    return 2;
  }
  try {
    const long long pixels = std::stoll(argv[1]);
    const unsigned long seed = std::stoul(argv[2]);
    if (pixels <= 0 || pixels > (1LL << 28) || seed > UINT32_MAX) {
      std::cerr << "pvn3d_sample_order: PIXELS must be 1..2^28 and SEED 0..2^32-1\n";
      return 2;
    }
    const auto order = pvn3d::kernels::random_sample_order(pixels, static_cast<uint32_t>(seed));
    std::ofstream out(argv[3], std::ios::binary);
    out.write(reinterpret_cast<const char*>(order.data()),
              static_cast<std::streamsize>(order.size() * sizeof(int32_t)));
    if (!out.flush()) {
      std::cerr << "pvn3d_sample_order: cannot write " << argv[3] << "\n";
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "pvn3d_sample_order: " << e.what() << "\n";
    return 2;
  }
}
