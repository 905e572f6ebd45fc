// The tracker (include/pvn3d/tracker.h) on ray-cast box sequences whose truth is known: it
// follows moving boxes from a perturbed seed, reports a loss (and asks for a detection) when an
// object is fully occluded, leaves the image or has no depth, recovers when seeded again, asks
// every K frames, keeps the better of a tracked and a detected pose, and refuses bad input with
// errors that name it.
#include "pvn3d/tracker.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "tests/support/device_test.h"
#include "tests/support/error_of.h"
#include "tests/support/track_scene.h"

namespace pvn3d::test {
namespace {

constexpr int kW = 640, kH = 480;

ModelSummary box_model() {
  ModelSummary m;
  m.config = "test";
  m.width = kW;
  m.height = kH;
  m.classes = {"background", "box_a", "box_b"};
  return m;
}

const Eigen::Vector3d kHalfA(0.05, 0.035, 0.025), kHalfB(0.04, 0.03, 0.045);

TrackerOptions box_options() {
  TrackerOptions o;
  o.model_points.resize(3);
  o.model_normals.resize(3);
  const Eigen::Vector3d halves[] = {kHalfA, kHalfA, kHalfB};
  for (int c = 1; c < 3; ++c)
    for (const auto& p : box_model_points(halves[c], 16)) {
      o.model_points[c].push_back({p[0], p[1], p[2]});
      o.model_normals[c].push_back({p[3], p[4], p[5]});
    }
  return o;
}

ObjectPose object_pose(int class_id, const std::string& name, const Eigen::Matrix3d& r,
                       const Eigen::Vector3d& t) {
  ObjectPose o;
  o.class_id = class_id;
  o.class_name = name;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      o.rotation[i][j] = r(i, j);
    o.translation[i] = t[i];
  }
  return o;
}

// The boxes of frame i: A slides right and turns, B comes closer and tilts.
std::vector<TrackBox> boxes_at(int i) {
  TrackBox a, b;
  a.half = kHalfA;
  a.rotation = Eigen::AngleAxisd(0.5 + 0.015 * i, Eigen::Vector3d(0.3, 1, 0.2).normalized())
                   .toRotationMatrix();
  a.translation = Eigen::Vector3d(-0.08 + 0.004 * i, 0.01, 0.75);
  b.half = kHalfB;
  b.rotation = Eigen::AngleAxisd(-0.4 - 0.01 * i, Eigen::Vector3d(1, 0.2, 0.4).normalized())
                   .toRotationMatrix();
  b.translation = Eigen::Vector3d(0.1, -0.03, 0.85 - 0.003 * i);
  return {a, b};
}

FrameResult seed_from(const std::vector<TrackBox>& boxes, double shift, double turn) {
  FrameResult r;
  r.usable = true;
  const char* names[] = {"box_a", "box_b"};
  for (size_t i = 0; i < boxes.size(); ++i) {
    const Eigen::Matrix3d off =
        Eigen::AngleAxisd(turn, Eigen::Vector3d(1, -0.7, 0.3).normalized()).toRotationMatrix();
    r.objects.push_back(object_pose(static_cast<int>(i) + 1, names[i], off * boxes[i].rotation,
                                    boxes[i].translation + Eigen::Vector3d(shift, -shift, shift)));
  }
  return r;
}

struct Frame {
  TrackFrame f;
  DepthImage depth() const { return {f.width, f.height, f.depth}; }
  CameraIntrinsics k() const { return {f.k.fx, f.k.fy, f.k.cx, f.k.cy}; }
};

Frame frame_of(const std::vector<TrackBox>& boxes) {
  return {render_track_frame(kW, kH, boxes, true, 0.01, 5)};
}

double translation_error(const TrackedObject& o, const TrackBox& b) {
  return (Eigen::Vector3d(o.translation[0], o.translation[1], o.translation[2]) - b.translation)
      .norm();
}
double rotation_error(const TrackedObject& o, const TrackBox& b) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r(i, j) = o.rotation[i][j];
  return Eigen::AngleAxisd(r * b.rotation.transpose()).angle();
}

class TrackerTest : public DeviceTest {};

TEST_F(TrackerTest, FollowsMovingBoxesFromAPerturbedSeed) {
  Tracker tracker(box_model(), box_options(), shared_device());
  EXPECT_TRUE(tracker.needs_detection());
  tracker.seed(seed_from(boxes_at(0), 0.006, 0.04));  // 1 cm and 2.3 degrees off
  EXPECT_FALSE(tracker.needs_detection());
  for (int i = 0; i < 20; ++i) {
    const auto boxes = boxes_at(i);
    const Frame f = frame_of(boxes);
    const TrackResult r = tracker.track(f.depth(), f.k(), f.f.depth_scale);
    ASSERT_EQ(r.objects.size(), 2u) << "frame " << i;
    EXPECT_FALSE(r.needs_detection) << r.detection_reason;
    for (size_t o = 0; o < 2; ++o) {
      const TrackedObject& t = r.objects[o];
      EXPECT_FALSE(t.lost) << "frame " << i << " " << t.class_name << " "
                           << track_loss_name(t.loss);
      EXPECT_LT(translation_error(t, boxes[o]), 0.002) << "frame " << i << " " << t.class_name;
      EXPECT_LT(rotation_error(t, boxes[o]), 0.02) << "frame " << i << " " << t.class_name;
      EXPECT_GT(t.confidence, 0.8) << "frame " << i << " " << t.class_name;
      EXPECT_EQ(t.frames_tracked, i + 1);
    }
  }
}

TEST_F(TrackerTest, FullOcclusionIsALossAndASeedRecovers) {
  Tracker tracker(box_model(), box_options(), shared_device());
  auto boxes = boxes_at(0);
  tracker.seed(seed_from(boxes, 0, 0));
  // A large untracked board in front of box A hides it completely.
  TrackBox board;
  board.half = Eigen::Vector3d(0.12, 0.12, 0.005);
  board.translation = Eigen::Vector3d(boxes[0].translation.x(), 0.01, 0.45);
  std::vector<TrackBox> hidden = boxes;
  hidden.push_back(board);
  const Frame f = frame_of(hidden);
  const TrackResult r = tracker.track(f.depth(), f.k(), f.f.depth_scale);
  ASSERT_EQ(r.objects.size(), 2u);
  EXPECT_TRUE(r.objects[0].lost);
  EXPECT_EQ(r.objects[0].loss, TrackLoss::kLowConfidence);
  EXPECT_LT(r.objects[0].confidence, 0.05);
  // The last good pose is reported, not a refined guess.
  EXPECT_LT(translation_error(r.objects[0], boxes[0]), 1e-6);
  EXPECT_FALSE(r.objects[1].lost);
  EXPECT_TRUE(r.needs_detection);
  EXPECT_NE(r.detection_reason.find("box_a"), std::string::npos) << r.detection_reason;
  EXPECT_EQ(tracker.tracked_objects(), 1);
  // Hidden for 10 frames: box B is still tracked, box A is not reported again.
  for (int i = 0; i < 10; ++i) {
    const TrackResult h = tracker.track(f.depth(), f.k(), f.f.depth_scale);
    ASSERT_EQ(h.objects.size(), 1u);
    EXPECT_EQ(h.objects[0].class_name, "box_b");
  }
  // The board goes; a detection seeds both again and both are tracked.
  tracker.seed(seed_from(boxes, 0.004, 0.02));
  const Frame clear = frame_of(boxes);
  const TrackResult back = tracker.track(clear.depth(), clear.k(), clear.f.depth_scale);
  ASSERT_EQ(back.objects.size(), 2u);
  for (size_t o = 0; o < 2; ++o) {
    EXPECT_FALSE(back.objects[o].lost);
    EXPECT_LT(translation_error(back.objects[o], boxes[o]), 0.002);
  }
}

// SeedMode::kKeepBetter: a wrong detection does not replace a good track, a right one replaces a
// wrong track, and a detected class not tracked yet is added.
TEST_F(TrackerTest, AKeepBetterSeedKeepsThePoseTheDepthSupportsBetter) {
  Tracker tracker(box_model(), box_options(), shared_device());
  const auto boxes = boxes_at(0);
  const Frame f = frame_of(boxes);
  // Box A tracked right, box B tracked turned by 90 degrees about its own z axis (a look-alike
  // pose the depth supports badly).
  FrameResult start = seed_from(boxes, 0, 0);
  const Eigen::Matrix3d turned =
      boxes[1].rotation * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  start.objects[1] = object_pose(2, "box_b", turned, boxes[1].translation);
  tracker.seed(start);
  const TrackResult first = tracker.track(f.depth(), f.k(), f.f.depth_scale);
  ASSERT_EQ(first.objects.size(), 2u);
  EXPECT_FALSE(first.objects[0].lost);
  const double b_error = rotation_error(first.objects[1], boxes[1]);
  EXPECT_GT(b_error, 0.5) << "the turned pose must stay wrong for this test to mean anything";
  // The detection: box A 6 cm off (beyond the ICP's reach), box B right.
  FrameResult detection = seed_from(boxes, 0, 0);
  detection.objects[0].translation[0] += 0.06;
  tracker.seed(detection, SeedMode::kKeepBetter);
  EXPECT_EQ(tracker.tracked_objects(), 2);
  const TrackResult r = tracker.track(f.depth(), f.k(), f.f.depth_scale);
  ASSERT_EQ(r.objects.size(), 2u);
  // A: the track won (it goes on), and stays right.
  EXPECT_FALSE(r.objects[0].lost);
  EXPECT_EQ(r.objects[0].frames_tracked, 2);
  EXPECT_LT(translation_error(r.objects[0], boxes[0]), 0.002);
  // B: the detection won (a fresh track), and is right.
  EXPECT_FALSE(r.objects[1].lost) << track_loss_name(r.objects[1].loss);
  EXPECT_EQ(r.objects[1].frames_tracked, 1);
  EXPECT_LT(rotation_error(r.objects[1], boxes[1]), 0.02);
  EXPECT_LT(translation_error(r.objects[1], boxes[1]), 0.002);

  // Only box B tracked; a detection of both adds box A.
  FrameResult only_b = seed_from(boxes, 0, 0);
  only_b.objects.erase(only_b.objects.begin());
  tracker.seed(only_b);
  EXPECT_EQ(tracker.tracked_objects(), 1);
  tracker.seed(seed_from(boxes, 0.003, 0.01), SeedMode::kKeepBetter);
  EXPECT_EQ(tracker.tracked_objects(), 2);
  const TrackResult both = tracker.track(f.depth(), f.k(), f.f.depth_scale);
  ASSERT_EQ(both.objects.size(), 2u);
  for (size_t o = 0; o < 2; ++o) {
    EXPECT_FALSE(both.objects[o].lost);
    EXPECT_LT(translation_error(both.objects[o], boxes[both.objects[o].class_id - 1]), 0.002);
  }
}

TEST_F(TrackerTest, AnObjectLeavingTheImageIsLost) {
  Tracker tracker(box_model(), box_options(), shared_device());
  auto boxes = boxes_at(0);
  boxes[0].translation.x() = 0.22;
  tracker.seed(seed_from(boxes, 0, 0));
  // Box A slides out of the right edge (x = 0.34 m at its depth) 1 cm a frame: followed, then
  // lost as having left the view once less than min_view_fraction of it is inside the image.
  TrackLoss loss = TrackLoss::kNone;
  int frame = 0;
  for (; frame < 30 && loss == TrackLoss::kNone; ++frame) {
    boxes[0].translation.x() += 0.01;
    const Frame f = frame_of(boxes);
    const TrackResult r = tracker.track(f.depth(), f.k(), f.f.depth_scale);
    ASSERT_EQ(r.objects.size(), 2u);
    EXPECT_FALSE(r.objects[1].lost);
    loss = r.objects[0].loss;
    // Half out of the image a box is free to slide along the visible faces (the image edge is no
    // edge of the object): accurate while it is all in view.
    if (r.objects[0].view_fraction > 0.9) {
      EXPECT_LT(translation_error(r.objects[0], boxes[0]), 0.002);
    }
  }
  EXPECT_EQ(loss, TrackLoss::kLeftView) << track_loss_name(loss);
  EXPECT_GT(boxes[0].translation.x(), 0.3);
  const Frame f = frame_of(boxes);
  // A pose behind the camera is out of view too.
  FrameResult behind = seed_from(boxes_at(0), 0, 0);
  behind.objects[1].translation = {0, 0, -0.5};
  tracker.seed(behind);
  const TrackResult b = tracker.track(f.depth(), f.k(), f.f.depth_scale);
  ASSERT_EQ(b.objects.size(), 2u);
  EXPECT_EQ(b.objects[1].loss, TrackLoss::kLeftView);
}

TEST_F(TrackerTest, AllInvalidDepthLosesEveryObject) {
  Tracker tracker(box_model(), box_options(), shared_device());
  tracker.seed(seed_from(boxes_at(0), 0, 0));
  Frame f = frame_of(boxes_at(0));
  std::fill(f.f.depth.begin(), f.f.depth.end(), 0);
  const TrackResult r = tracker.track(f.depth(), f.k(), f.f.depth_scale);
  ASSERT_EQ(r.objects.size(), 2u);
  for (const TrackedObject& o : r.objects) {
    EXPECT_TRUE(o.lost);
    EXPECT_EQ(o.loss, TrackLoss::kNoDepth);
  }
  EXPECT_TRUE(r.needs_detection);
  EXPECT_EQ(tracker.tracked_objects(), 0);
  // Nothing tracked: no objects, still asking.
  const TrackResult n = tracker.track(f.depth(), f.k(), f.f.depth_scale);
  EXPECT_TRUE(n.objects.empty());
  EXPECT_EQ(n.detection_reason, "nothing is tracked");
}

TEST_F(TrackerTest, AsksForADetectionEveryKFrames) {
  TrackerOptions o = box_options();
  o.redetect_every = 3;
  Tracker tracker(box_model(), o, shared_device());
  tracker.seed(seed_from(boxes_at(0), 0, 0));
  const Frame f = frame_of(boxes_at(0));
  for (int i = 1; i <= 3; ++i) {
    const TrackResult r = tracker.track(f.depth(), f.k(), f.f.depth_scale);
    EXPECT_EQ(r.needs_detection, i == 3) << "frame " << i << ": " << r.detection_reason;
    EXPECT_EQ(r.frames_since_detection, i);
  }
  EXPECT_TRUE(tracker.needs_detection());
  tracker.seed(seed_from(boxes_at(0), 0, 0));
  EXPECT_FALSE(tracker.needs_detection());
}

TEST_F(TrackerTest, RefusesBadInputByName) {
  Tracker tracker(box_model(), box_options(), shared_device());
  const auto boxes = boxes_at(0);
  FrameResult other = seed_from(boxes, 0, 0);
  other.objects[0].class_name = "mug";  // another model's class 1
  EXPECT_NE(error_of([&] { tracker.seed(other); }).find("another model"), std::string::npos);
  other = seed_from(boxes, 0, 0);
  other.objects[1].class_id = 9;
  EXPECT_NE(error_of([&] { tracker.seed(other); }).find("classes 1..2"), std::string::npos);
  FrameResult nan = seed_from(boxes, 0, 0);
  nan.objects[0].translation[2] = std::nan("");
  EXPECT_NE(error_of([&] { tracker.seed(nan); }).find("not finite"), std::string::npos);
  FrameResult skew = seed_from(boxes, 0, 0);
  skew.objects[1].rotation[0][0] = 2;
  EXPECT_NE(error_of([&] { tracker.seed(skew); }).find("not a rotation"), std::string::npos);
  FrameResult many = seed_from(boxes, 0, 0);
  for (int i = 0; i < 8; ++i)
    many.objects.push_back(many.objects[0]);
  EXPECT_NE(error_of([&] { tracker.seed(many); }).find("max_objects"), std::string::npos);
  // A failed seed changes nothing: still waiting for the first one.
  EXPECT_TRUE(tracker.needs_detection());

  tracker.seed(seed_from(boxes, 0, 0));
  const TrackFrame small = render_track_frame(320, 240, boxes);
  const DepthImage d{320, 240, small.depth};
  const CameraIntrinsics k{small.k.fx, small.k.fy, small.k.cx, small.k.cy};
  EXPECT_NE(error_of([&] { tracker.track(d, k, 10000); }).find("the tracker takes 640 x 480"),
            std::string::npos);
  const Frame f = frame_of(boxes);
  EXPECT_NE(error_of([&] {
              tracker.track(f.depth(), {0, 500, 320, 240}, 10000);
            }).find("camera"),
            std::string::npos);
  EXPECT_NE(error_of([&] { tracker.track(f.depth(), f.k(), std::nanf("")); }).find("camera"),
            std::string::npos);
  EXPECT_EQ(tracker.tracked_objects(), 2);
}

TEST_F(TrackerTest, RefusesInconsistentOptionsByName) {
  TrackerOptions o = box_options();
  o.model_points[2].push_back({0, 0, 0});  // one more point than normals
  EXPECT_NE(error_of([&] { Tracker(box_model(), o, shared_device()); }).find("class 2 has"),
            std::string::npos);
  o = box_options();
  o.model_points.clear();
  EXPECT_NE(error_of([&] { Tracker(box_model(), o, shared_device()); }).find("model_points"),
            std::string::npos);
  o = box_options();
  o.model_points.resize(5);
  o.model_normals.resize(5);
  EXPECT_NE(error_of([&] { Tracker(box_model(), o, shared_device()); }).find("the model 3"),
            std::string::npos);
  o = box_options();
  o.gate = 0.1f;  // wider than the initial gate
  EXPECT_NE(error_of([&] { Tracker(box_model(), o, shared_device()); }).find("initial_gate"),
            std::string::npos);
  // A class without model points cannot be seeded.
  o = box_options();
  o.model_points[2].clear();
  o.model_normals[2].clear();
  Tracker partial(box_model(), o, shared_device());
  EXPECT_NE(error_of([&] { partial.seed(seed_from(boxes_at(0), 0, 0)); }).find("no model points"),
            std::string::npos);
}

}  // namespace
}  // namespace pvn3d::test
