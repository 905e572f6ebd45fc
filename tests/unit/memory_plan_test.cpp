#include "runtime/memory_plan.h"

#include <gtest/gtest.h>

#include <random>

#include "runtime/error.h"

namespace pvn3d {
namespace {

// Invariants every plan must hold: aligned offsets, inside the arena, and no two tensors that are
// alive at the same step share a byte.
void expect_valid(const std::vector<MemoryRequest>& req, const MemoryPlan& plan, size_t align) {
  ASSERT_EQ(plan.placements.size(), req.size());
  for (size_t i = 0; i < req.size(); ++i) {
    const Placement& p = plan.placements[i];
    ASSERT_LT(p.arena, plan.arena_bytes.size());
    EXPECT_EQ(p.offset % align, 0u) << req[i].name;
    EXPECT_LE(p.offset + req[i].bytes, plan.arena_bytes[p.arena]) << req[i].name;
    for (size_t j = i + 1; j < req.size(); ++j) {
      const Placement& q = plan.placements[j];
      const bool alive_together =
          req[i].first_use <= req[j].last_use && req[j].first_use <= req[i].last_use;
      const bool share = p.arena == q.arena && p.offset < q.offset + req[j].bytes &&
                         q.offset < p.offset + req[i].bytes;
      EXPECT_FALSE(alive_together && share) << req[i].name << " and " << req[j].name;
    }
  }
}

TEST(MemoryPlan, ChainReusesTwoSlots) {
  // t0 -> t1 -> ... -> t11, each tensor read only by the next step: two slots suffice.
  std::vector<MemoryRequest> req;
  for (int i = 0; i < 12; ++i)
    req.push_back({"t" + std::to_string(i), 1000, i, i + 1});
  MemoryPlan plan = plan_memory(req, 16, 1 << 30);
  expect_valid(req, plan, 16);
  EXPECT_EQ(plan.naive_bytes, 12u * 1008);
  EXPECT_EQ(plan.planned_bytes(), 2u * 1008);
}

TEST(MemoryPlan, OverlappingLifetimesNeverShare) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> step(0, 60), len(0, 12), size(1, 5000);
  std::vector<MemoryRequest> req;
  for (int i = 0; i < 300; ++i) {
    int first = step(rng);
    req.push_back(
        {"r" + std::to_string(i), static_cast<size_t>(size(rng)), first, first + len(rng)});
  }
  MemoryPlan plan = plan_memory(req, 64, 1 << 30);
  expect_valid(req, plan, 64);
  EXPECT_LT(plan.planned_bytes(), plan.naive_bytes / 2);
}

TEST(MemoryPlan, SplitsIntoArenasUnderTheLimit) {
  // Five 400-byte tensors alive together do not fit one 1000-byte arena.
  std::vector<MemoryRequest> req;
  for (int i = 0; i < 5; ++i)
    req.push_back({"t" + std::to_string(i), 400, 0, 3});
  MemoryPlan plan = plan_memory(req, 16, 1000);
  expect_valid(req, plan, 16);
  EXPECT_EQ(plan.arena_bytes.size(), 3u);
  for (size_t b : plan.arena_bytes)
    EXPECT_LE(b, 1000u);
}

TEST(MemoryPlan, RefusesATensorLargerThanAnArenaNamingIt) {
  std::vector<MemoryRequest> req = {{"small", 10, 0, 1}, {"huge_embedding", 5 << 20, 0, 1}};
  try {
    plan_memory(req, 16, 1 << 20);
    FAIL() << "expected GraphError";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("huge_embedding"), std::string::npos) << e.what();
  }
}

TEST(MemoryPlan, RejectsBadAlignment) {
  EXPECT_THROW(plan_memory({}, 24, 1 << 20), GraphError);
}

}  // namespace
}  // namespace pvn3d
