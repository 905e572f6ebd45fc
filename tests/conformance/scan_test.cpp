// exclusive_scan against its reference, exactly: sizes around the block size and a full image.
//
// The op runs as several dispatches; this file exercises every one of its shaders through it:
// scan_blocks, scan_sums and scan_apply.
#include <gtest/gtest.h>

#include <random>

#include "kernels/scan.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"

namespace pvn3d::test {
namespace {

TEST_F(DeviceTest, ScanMatchesReference) {
  for (int64_t n : {1, 17, 1023, 1024, 1025, 4099, 307200}) {
    std::mt19937 rng(static_cast<uint32_t>(n));
    std::vector<int32_t> v(n);
    for (auto& x : v)
      x = static_cast<int32_t>(rng() % 4);
    Graph g;
    auto o = g.add("scan", std::make_shared<kernels::ScanOp>(), {g.input("v", i32({n}))});
    g.output("scan", o[0]);
    g.output("sums", o[1]);
    Plan plan(ctx(), g);
    plan.set_input("v", v);
    plan.run();
    const auto want = kernels::exclusive_scan_reference(v);
    PVN3D_EXPECT_EXACT("exclusive_scan_N" + std::to_string(n), output_i32(plan, "scan"), want);
    const auto sums = output_i32(plan, "sums");
    EXPECT_EQ(sums.back(), want.back() + v.back()) << "total, N " << n;
  }
}

}  // namespace
}  // namespace pvn3d::test
