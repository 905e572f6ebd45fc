#include "runtime/hazard_tracker.h"

#include <gtest/gtest.h>

namespace pvn3d {
namespace {

const MemoryRange a{0, 0, 100}, a_tail{0, 50, 150}, b{0, 100, 200}, other{1, 0, 100};

TEST(HazardTracker, ReadAfterWriteNeedsBarrier) {
  HazardTracker h;
  h.add({}, std::vector{a});
  EXPECT_TRUE(h.needs_barrier(std::vector{a_tail}, {}));
}

TEST(HazardTracker, WriteAfterReadNeedsBarrier) {
  HazardTracker h;
  h.add(std::vector{a}, {});
  EXPECT_TRUE(h.needs_barrier({}, std::vector{a_tail}));
}

TEST(HazardTracker, WriteAfterWriteNeedsBarrier) {
  HazardTracker h;
  h.add({}, std::vector{a});
  EXPECT_TRUE(h.needs_barrier({}, std::vector{a}));
}

TEST(HazardTracker, ReadsAndDisjointRangesRunTogether) {
  HazardTracker h;
  h.add(std::vector{a}, std::vector{b});
  EXPECT_FALSE(h.needs_barrier(std::vector{a}, {}));                         // read after read
  EXPECT_FALSE(h.needs_barrier(std::vector{other}, std::vector{other}));     // another buffer
  EXPECT_FALSE(h.needs_barrier({}, std::vector{MemoryRange{0, 200, 300}}));  // adjacent
}

TEST(HazardTracker, BarrierClearsPendingAccesses) {
  HazardTracker h;
  h.add({}, std::vector{a});
  h.barrier();
  EXPECT_FALSE(h.needs_barrier(std::vector{a}, std::vector{a}));
}

}  // namespace
}  // namespace pvn3d
