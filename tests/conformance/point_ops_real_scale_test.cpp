// The data-dependent point ops on a real-scale cloud (tests/support/real_depth_scene.h: the
// N = 12288 pixels PVN3D samples from a 640 x 480 frame with range to 5 m, depth edges, isolated
// fragments and flying pixels) and at the largest sizes they accept, against their CPU
// references, exactly. On lavapipe of Mesa 22.3 these are also the loop-budget tests of the ops
// (docs/developing.md, "The loop budget"): a bound computed too low gives wrong indices here.
#include <gtest/gtest.h>

#include <random>

#include "kernels/ball_query.h"
#include "kernels/furthest_point_sample.h"
#include "kernels/group_by_label.h"
#include "kernels/sample_points.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/plan_io.h"
#include "tests/support/real_depth_scene.h"

namespace pvn3d::test {
namespace {

using namespace kernels;

// The sampled cloud as [3, N] (the point branch's input xyz), and the whole valid cloud.
struct RealClouds {
  std::vector<float> sampled, full;
  int64_t n = 0, full_n = 0;
};

RealClouds real_clouds() {
  const RealDepthScene s = make_real_depth_scene(480, 640, 11);
  const auto xyz = real_scene_points(s);
  const int64_t pixels = 480 * 640;
  const auto sample = sample_points_reference(xyz, random_sample_order(pixels, 2), 12288, 0);
  RealClouds c;
  c.n = static_cast<int64_t>(sample.choose.size());
  c.sampled.resize(3 * c.n);
  for (int64_t i = 0; i < c.n; ++i)
    for (int k = 0; k < 3; ++k)
      c.sampled[k * c.n + i] = xyz[k * pixels + sample.choose[i]];
  std::vector<int64_t> valid;
  for (int64_t q = 0; q < pixels; ++q)
    if (xyz[2 * pixels + q] > 0) valid.push_back(q);
  c.full_n = static_cast<int64_t>(valid.size());
  c.full.resize(3 * c.full_n);
  for (int64_t i = 0; i < c.full_n; ++i)
    for (int k = 0; k < 3; ++k)
      c.full[k * c.full_n + i] = xyz[k * pixels + valid[i]];
  return c;
}

std::vector<float> first_points(const std::vector<float>& xyz, int64_t n, int64_t take) {
  std::vector<float> out(3 * take);
  for (int k = 0; k < 3; ++k)
    std::copy_n(xyz.begin() + k * n, take, out.begin() + k * take);
  return out;
}

struct FpsRun {
  std::vector<int32_t> idx;
  std::vector<float> centres;
};

FpsRun run_fps(Context& ctx, const std::vector<float>& xyz, int64_t n, int64_t npoint) {
  Graph g;
  const auto r = add_furthest_point_sample(g, "fps", g.input("xyz", f32({3, n})), npoint);
  g.output("idx", r.idx);
  g.output("centres", r.centres);
  Plan plan(ctx, g);
  plan.set_input("xyz", xyz);
  plan.run();
  return {output_i32(plan, "idx"), plan.output("centres")};
}

std::vector<int32_t> run_ball_query(Context& ctx, const std::vector<float>& xyz, int64_t n,
                                    const std::vector<float>& centres, int64_t npoint,
                                    const std::vector<BallQueryScale>& scales) {
  Graph g;
  const TensorId idx = add_ball_query(g, "ball", g.input("xyz", f32({3, n})),
                                      g.input("centres", f32({3, npoint})), scales);
  g.output("idx", idx);
  Plan plan(ctx, g);
  plan.set_input("xyz", xyz);
  plan.set_input("centres", centres);
  plan.run();
  return output_i32(plan, "idx");
}

// SA1 of PVN3D: 2048 centres by FPS over the sampled cloud, then both of its radii.
TEST_F(DeviceTest, FpsAndBallQueryOnARealScaleCloud) {
  const RealClouds c = real_clouds();
  const FpsRun fps = run_fps(ctx(), c.sampled, c.n, 2048);
  const FpsReference want = furthest_point_sample_reference(c.sampled, c.n, 2048);
  PVN3D_EXPECT_EXACT("fps_real_640x480_N12288_npoint2048", fps.idx, want.idx);
  const std::vector<BallQueryScale> sa1 = {{0.0175f, 16}, {0.025f, 32}};
  PVN3D_EXPECT_EXACT("ball_query_real_640x480_N12288_sa1",
                     run_ball_query(ctx(), c.sampled, c.n, want.centres, 2048, sa1),
                     ball_query_reference(c.sampled, c.n, want.centres, 2048, sa1));
}

// The largest clouds: FPS past the loop variant's 64 invocations (30000 points, 4096 picks over
// three dispatches), ball query over 100000 points of the full frame with wide radii that fill
// few lists (every near block scanned).
TEST_F(DeviceTest, FpsAndBallQueryAtTheirLargestSizes) {
  const RealClouds c = real_clouds();
  const int64_t n = std::min<int64_t>(30000, c.full_n);
  const auto xyz = first_points(c.full, c.full_n, n);
  PVN3D_EXPECT_EXACT("fps_real_full_N30000_npoint4096", run_fps(ctx(), xyz, n, 4096).idx,
                     furthest_point_sample_reference(xyz, n, 4096).idx);
  const int64_t big = std::min<int64_t>(100000, c.full_n);
  const auto cloud = first_points(c.full, c.full_n, big);
  const FpsReference centres = furthest_point_sample_reference(cloud, big, 256);
  const std::vector<BallQueryScale> wide = {{0.3f, 64}, {0.05f, 512}};
  PVN3D_EXPECT_EXACT("ball_query_real_full_N100000_npoint256_wide",
                     run_ball_query(ctx(), cloud, big, centres.centres, 256, wide),
                     ball_query_reference(cloud, big, centres.centres, 256, wide));
}

// group_by_label at its largest N (49152): 22 classes with a background of -1 and label 0, the
// classes in long runs as a segmentation of real points gives them.
TEST_F(DeviceTest, GroupByLabelAtItsLargestSize) {
  const int64_t n = 49152;
  std::mt19937 rng(5);
  std::vector<int32_t> labels(n);
  int32_t current = 0;
  for (int64_t i = 0; i < n; ++i) {
    if (rng() % 97 == 0) current = static_cast<int32_t>(rng() % 23) - 1;
    labels[i] = rng() % 50 == 0 ? static_cast<int32_t>(rng() % 22) : current;
  }
  Graph g;
  const Groups r = add_group_by_label(g, "groups", g.input("labels", i32({n})), 22, 1);
  g.output("order", r.order);
  g.output("offsets", r.offsets);
  g.output("slot_of", r.slot_of);
  g.output("slot_group", r.slot_group);
  Plan plan(ctx(), g);
  plan.set_input("labels", labels);
  plan.run();
  const GroupsReference want = group_by_label_reference(labels, 22, 1);
  PVN3D_EXPECT_EXACT("group_by_label_N49152_order", output_i32(plan, "order"), want.order);
  PVN3D_EXPECT_EXACT("group_by_label_N49152_offsets", output_i32(plan, "offsets"), want.offsets);
  PVN3D_EXPECT_EXACT("group_by_label_N49152_slot_of", output_i32(plan, "slot_of"), want.slot_of);
  PVN3D_EXPECT_EXACT("group_by_label_N49152_slot_group", output_i32(plan, "slot_group"),
                     want.slot_group);
}

}  // namespace
}  // namespace pvn3d::test
