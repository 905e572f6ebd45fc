// The conv2d mode of pvn3d-bench-ops (see conv2d_bench.cpp).
#pragma once

namespace pvn3d::bench {

// argv[1] is "conv2d"; returns the process exit code.
int bench_conv2d(int argc, char** argv);

}  // namespace pvn3d::bench
