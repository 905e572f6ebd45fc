// Voting and fitting end to end on the device, single- and multi-instance: head outputs computed
// from known poses go through PostProcessor; the recovered poses are compared with the truth.
#include <gtest/gtest.h>

#include "host/pose/post_processor.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/pose_scene.h"

namespace pvn3d::test {
namespace {

using pose::InstancePose;
using pose::PostProcessOptions;
using pose::PostProcessor;

constexpr int kClasses = 5;
constexpr int kKeypoints = 8;

NetworkConfig config_for(int64_t n) {
  NetworkConfig c = NetworkConfig::tiny(kClasses);
  c.num_points = static_cast<int>(n);
  c.num_keypoints = kKeypoints;
  return c;
}

std::vector<InstancePose> run_post(Context& ctx, const PoseScene& s, const VotingSpec& voting,
                                   const PostProcessOptions& options) {
  Graph g;
  pose::HeadTensors h;
  h.seg_logits = g.input("seg", f32({s.classes, s.n}));
  h.kp_offsets = g.input("kp", f32({3 * s.keypoints, s.n}));
  h.ctr_offsets = g.input("ctr", f32({3, s.n}));
  h.xyz = g.input("xyz", f32({3, s.n}));
  PostProcessor post(config_for(s.n), s.objects, voting, options);
  post.build(g, h);
  Plan plan(ctx, g);
  plan.set_input("seg", s.seg);
  plan.set_input("kp", s.kp);
  plan.set_input("ctr", s.ctr);
  plan.set_input("xyz", s.xyz);
  plan.run();
  return post.read(plan);
}

struct Errors {
  double translation_mm, rotation_deg;
};

Errors errors(const InstancePose& got, const pose::RigidTransform& want) {
  return {(got.pose.translation - want.translation).norm() * 1000,
          pose::rotation_error_deg(got.pose.rotation, want.rotation)};
}

const InstancePose* find_class(const std::vector<InstancePose>& poses, int cls) {
  for (const auto& p : poses)
    if (p.class_id == cls) return &p;
  return nullptr;
}

std::vector<PlacedObject> three_objects() {
  return {{1, make_pose(0.3, 1, 0.2, 35, {-0.15, 0.05, 0.8}), 400},
          {2, make_pose(-1, 0.4, 0.7, 120, {0.12, -0.06, 0.9}), 350},
          {4, make_pose(0.1, -0.2, 1, -70, {0.02, 0.14, 1.0}), 300}};
}

const VotingSpec kYcb{0.08f, true, true};
const VotingSpec kLinemod{0.08f, false, false};

void expect_recovers(const std::vector<InstancePose>& poses,
                     const std::vector<PlacedObject>& objects, double max_mm, double max_deg,
                     const std::string& what) {
  EXPECT_EQ(poses.size(), objects.size()) << what;
  for (const auto& o : objects) {
    const InstancePose* p = find_class(poses, o.class_id);
    ASSERT_NE(p, nullptr) << what << ": class " << o.class_id << " not found";
    const Errors e = errors(*p, o.pose);
    std::printf("[pose] %-28s class %d: %.4f mm, %.4f deg, %d points, %d inliers\n", what.c_str(),
                o.class_id, e.translation_mm, e.rotation_deg, p->num_points, p->num_inliers);
    EXPECT_LT(e.translation_mm, max_mm) << what << " class " << o.class_id;
    EXPECT_LT(e.rotation_deg, max_deg) << what << " class " << o.class_id;
  }
}

TEST_F(DeviceTest, PoseVotingRecoversCleanPosesYcb) {
  const auto objs = three_objects();
  const PoseScene s = make_pose_scene(kClasses, kKeypoints, objs, 200, {}, 1);
  expect_recovers(run_post(ctx(), s, kYcb, {}), objs, 1.0, 0.1, "clean ycb");
}

TEST_F(DeviceTest, PoseVotingRecoversCleanPosesLinemod) {
  const auto objs = three_objects();
  const PoseScene s = make_pose_scene(kClasses, kKeypoints, objs, 200, {}, 2);
  expect_recovers(run_post(ctx(), s, kLinemod, {}), objs, 1.0, 0.1, "clean linemod");
}

TEST_F(DeviceTest, PoseVotingToleratesNoiseAndOutliers) {
  const auto objs = three_objects();
  for (float outliers : {0.1f, 0.2f}) {
    SceneNoise noise{0.005f, outliers, 0.0f};
    const PoseScene s = make_pose_scene(kClasses, kKeypoints, objs, 200, noise, 3);
    const std::string tag = "noise 5mm, outliers " + std::to_string(int(outliers * 100)) + "%";
    expect_recovers(run_post(ctx(), s, kYcb, {}), objs, 3.0, 1.5, tag + " ycb");
    expect_recovers(run_post(ctx(), s, kLinemod, {}), objs, 3.0, 1.5, tag + " linemod");
  }
}

// Moving only the densest seed gives the same poses to within micrometres.
TEST_F(DeviceTest, PoseVotingDensestSeedsMatchTheOfficialMeanShift) {
  const auto objs = three_objects();
  const PoseScene s = make_pose_scene(kClasses, kKeypoints, objs, 200, {0.005f, 0.15f, 0}, 8);
  PostProcessOptions fast;
  fast.mean_shift_seeds = kernels::MeanShiftSeeds::kDensest;
  for (const VotingSpec& voting : {kYcb, kLinemod}) {
    const auto official = run_post(ctx(), s, voting, {});
    const auto densest = run_post(ctx(), s, voting, fast);
    expect_recovers(densest, objs, 3.0, 1.5,
                    voting.refine_mask ? "densest ycb" : "densest linemod");
    ASSERT_EQ(official.size(), densest.size());
    for (size_t i = 0; i < official.size(); ++i) {
      EXPECT_EQ(official[i].class_id, densest[i].class_id);
      EXPECT_EQ(official[i].num_inliers, densest[i].num_inliers);
      EXPECT_LT((official[i].pose.translation - densest[i].pose.translation).norm(), 2e-5);
      EXPECT_LT(pose::rotation_error_deg(official[i].pose.rotation, densest[i].pose.rotation),
                0.01);
    }
  }
}

// YCB's mask refinement gives mislabelled points back to the object whose centre their vote
// names: every instance ends up with exactly its own points. Without refinement (LineMOD's
// rule) the instances keep the wrong labels, and only the robustness of mean-shift saves the
// poses.
TEST_F(DeviceTest, PoseVotingMaskRefinementFixesMislabels) {
  const auto objs = three_objects();
  SceneNoise noise{0.002f, 0.0f, 0.25f};
  const PoseScene s = make_pose_scene(kClasses, kKeypoints, objs, 200, noise, 4);
  const auto refined = run_post(ctx(), s, kYcb, {});
  expect_recovers(refined, objs, 2.0, 1.0, "mislabels ycb");
  const auto unrefined = run_post(ctx(), s, kLinemod, {});
  expect_recovers(unrefined, objs, 2.0, 1.0, "mislabels linemod");
  int moved = 0;
  for (const auto& o : objs) {
    EXPECT_EQ(find_class(refined, o.class_id)->num_points, o.points) << "class " << o.class_id;
    moved += std::abs(find_class(unrefined, o.class_id)->num_points - o.points);
  }
  EXPECT_GT(moved, 0);
}

// Multi-instance mode: two copies of one object 0.3 m apart.
TEST_F(DeviceTest, PoseVotingSeparatesTwoInstances) {
  const std::vector<PlacedObject> objs = {{3, make_pose(0.2, 1, 0.1, 40, {-0.15, 0.0, 0.85}), 350},
                                          {3, make_pose(1, 0.3, -0.5, -60, {0.15, 0.0, 0.85}), 300},
                                          {1, make_pose(0, 1, 0, 10, {0.0, 0.15, 0.95}), 250}};
  const PoseScene s = make_pose_scene(kClasses, kKeypoints, objs, 150, {0.003f, 0.1f, 0}, 5);

  PostProcessOptions multi;
  multi.multi_instance = true;
  multi.min_votes = 50;
  for (const VotingSpec& voting : {kYcb, kLinemod}) {
    const std::string tag = voting.refine_mask ? "ycb" : "linemod";
    const auto poses = run_post(ctx(), s, voting, multi);
    std::vector<const InstancePose*> copies;
    for (const auto& p : poses)
      if (p.class_id == 3) copies.push_back(&p);
    ASSERT_EQ(copies.size(), 2u) << tag;
    EXPECT_EQ(poses.size(), 3u) << tag;
    // Each true copy is matched by exactly one instance.
    for (int k = 0; k < 2; ++k) {
      double best_mm = 1e9, best_deg = 0;
      for (const InstancePose* p : copies) {
        const Errors e = errors(*p, objs[k].pose);
        if (e.translation_mm < best_mm) best_mm = e.translation_mm, best_deg = e.rotation_deg;
      }
      std::printf("[pose] two instances %-8s copy %d: %.3f mm, %.3f deg\n", tag.c_str(), k, best_mm,
                  best_deg);
      EXPECT_LT(best_mm, 3.0) << tag;
      EXPECT_LT(best_deg, 1.5) << tag;
    }
    EXPECT_NE(copies[0]->instance, copies[1]->instance);

    // The official behaviour: one instance per class.
    const auto single = run_post(ctx(), s, voting, {});
    int of_class = 0;
    for (const auto& p : single)
      of_class += p.class_id == 3;
    EXPECT_EQ(of_class, 1) << tag;
  }
}

TEST_F(DeviceTest, PoseVotingReportsNothingForAbsentClasses) {
  // Only background points: no instance at all.
  const PoseScene s = make_pose_scene(kClasses, kKeypoints, {}, 300, {}, 6);
  EXPECT_TRUE(run_post(ctx(), s, kYcb, {}).empty());
  EXPECT_TRUE(run_post(ctx(), s, kLinemod, {}).empty());
}

TEST(PostProcessor, RejectsMismatchedObjects) {
  const PoseScene s = make_pose_scene(kClasses, kKeypoints, {}, 10, {}, 7);
  std::vector<ObjectInfo> fewer(s.objects.begin(), s.objects.end() - 1);
  EXPECT_THROW(PostProcessor(config_for(s.n), fewer, kYcb), std::invalid_argument);
  auto wrong = s.objects;
  wrong[0].keypoints.pop_back();
  EXPECT_THROW(PostProcessor(config_for(s.n), wrong, kYcb), std::invalid_argument);
  PostProcessOptions bad;
  bad.multi_instance = true;
  bad.min_votes = 0;
  EXPECT_THROW(PostProcessor(config_for(s.n), s.objects, kYcb, bad), std::invalid_argument);
}

}  // namespace
}  // namespace pvn3d::test
