// Frames in flight (submit / poll / wait), estimators sharing a device on several threads, and the
// errors the API promises as values: a full queue of frames, unknown tickets, a moved-from
// estimator, a frame that exceeds device_timeout_ms and the failed estimator it leaves. Results
// are compared with the same frames estimated one at a time by an estimator with one frame in
// flight, and valid-point counts with the depth images themselves.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "pvn3d/pose_estimator.h"
#include "tests/support/device_test.h"
#include "tests/support/error_of.h"
#include "tests/support/estimator_fixture.h"

namespace pvn3d::test {
namespace {

class EstimatorAsync : public DeviceTest {};

// The tiny frame with the depth of its left half removed: another valid-point count, other poses.
std::vector<uint16_t> right_half_depth(const TinyFrame& f, int* valid) {
  std::vector<uint16_t> d = f.depth.data;
  *valid = 0;
  for (int y = 0; y < f.depth.height; ++y)
    for (int x = 0; x < f.depth.width; ++x) {
      uint16_t& v = d[static_cast<size_t>(y * f.depth.width + x)];
      if (x < f.depth.width / 2) v = 0;
      *valid += v > 0;
    }
  return d;
}

int valid_pixels(const TinyFrame& f) {
  int n = 0;
  for (uint16_t d : f.depth.data)
    n += d > 0;
  return n;
}

TEST_F(EstimatorAsync, TwoFramesInFlightWaitedForInAnyOrderMatchOneAtATime) {
  const TinyFrame f = TinyFrame::load();
  int half_valid = 0;
  const std::vector<uint16_t> half = right_half_depth(f, &half_valid);
  const Frame a = f.frame();
  Frame b = a;
  b.depth = {f.depth.width, f.depth.height, half};

  EstimatorOptions one = keep_all_poses();
  one.frames_in_flight = 1;
  PoseEstimator serial = make_tiny_estimator(one);
  const FrameResult want_a = serial.estimate(a);
  const FrameResult want_b = serial.estimate(b);
  EXPECT_EQ(want_a.valid_points, valid_pixels(f));
  EXPECT_EQ(want_b.valid_points, half_valid);

  PoseEstimator est = make_tiny_estimator();  // frames_in_flight = 2, the default
  for (int round = 0; round < 2; ++round) {
    const Ticket ta = est.submit(a);
    const Ticket tb = est.submit(b);
    EXPECT_EQ(tb.id, ta.id + 1);
    EXPECT_EQ(error_of([&] { est.submit(a); }),
              "2 frames are in flight already (tickets " + std::to_string(ta.id) + ", " +
                  std::to_string(tb.id) + "): wait() for one before submitting another");
    // In reverse order in the first round, in order in the second.
    FrameResult got_a, got_b;
    if (round == 0) {
      got_b = est.wait(tb);
      got_a = est.wait(ta);
    } else {
      got_a = est.wait(ta);
      got_b = est.wait(tb);
    }
    expect_same_poses(got_a, want_a);
    expect_same_poses(got_b, want_b);
    EXPECT_EQ(error_of([&] { est.wait(ta); }),
              "wait: ticket " + std::to_string(ta.id) +
                  " is not in flight (already waited for, or not submitted by this estimator)");
  }
}

TEST_F(EstimatorAsync, PollTurnsTrueWhenTheDeviceIsDone) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make_tiny_estimator();
  const Ticket t = est.submit(f.frame());
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (!est.poll(t) && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(est.poll(t));
  const FrameResult r = est.wait(t);
  EXPECT_EQ(r.valid_points, valid_pixels(f));
  EXPECT_EQ(error_of([&] { est.poll(t); }),
            "poll: ticket " + std::to_string(t.id) +
                " is not in flight (already waited for, or not submitted by this estimator)");
  EXPECT_EQ(error_of([&] { est.poll(Ticket{}); }),
            "poll: ticket 0 is not in flight (already waited for, or not submitted by this "
            "estimator)");
}

TEST_F(EstimatorAsync, EstimatorsSharingADeviceOnTwoThreadsMatchOneAlone) {
  const TinyFrame f = TinyFrame::load();
  const Frame frame = f.frame();
  const FrameResult alone = make_tiny_estimator().estimate(frame);
  std::vector<FrameResult> results[2];
  auto worker = [&](std::vector<FrameResult>* out) {
    PoseEstimator est = make_tiny_estimator();
    for (int i = 0; i < 3; ++i) {
      const Ticket t1 = est.submit(frame);
      const Ticket t2 = est.submit(frame);
      out->push_back(est.wait(t1));
      out->push_back(est.wait(t2));
    }
  };
  std::thread first(worker, &results[0]), second(worker, &results[1]);
  first.join();
  second.join();
  for (const auto& list : results) {
    ASSERT_EQ(list.size(), 6u);
    for (const FrameResult& r : list)
      expect_same_poses(r, alone);
  }
}

TEST_F(EstimatorAsync, AMovedFromEstimatorThrowsStateError) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator a = make_tiny_estimator();
  PoseEstimator b = std::move(a);
  const std::string moved =
      "this PoseEstimator was moved from: it holds no model or device any more; use the "
      "estimator it was moved to";
  EXPECT_THROW(a.estimate(f.frame()), StateError);
  EXPECT_EQ(error_of([&] { a.submit(f.frame()); }), moved);
  EXPECT_EQ(error_of([&] { a.wait(Ticket{1}); }), moved);
  EXPECT_EQ(error_of([&] { (void)a.model(); }), moved);
  EXPECT_EQ(b.estimate(f.frame()).valid_points, valid_pixels(f));
  a = std::move(b);  // assigning to a moved-from estimator makes it usable again
  EXPECT_EQ(a.estimate(f.frame()).valid_points, valid_pixels(f));
}

TEST_F(EstimatorAsync, AFrameBeyondTheDeviceTimeoutFailsTheEstimator) {
  const TinyFrame f = TinyFrame::load();
  EstimatorOptions o = keep_all_poses();
  o.device_timeout_ms = 0;  // wait() gives up unless the device has already finished
  PoseEstimator est = make_tiny_estimator(o);
  const Ticket t = est.submit(f.frame());
  // The network's hundreds of dispatches cannot have finished between two calls.
  try {
    est.wait(t);
    FAIL() << "wait() with a zero timeout returned";
  } catch (const VulkanError& e) {
    EXPECT_EQ(e.result(), 2);  // VK_TIMEOUT
    EXPECT_EQ(std::string(e.what()).find("vkWaitForFences timed out after 0 ms"), 0u) << e.what();
  }
  const std::string later = error_of([&] { est.estimate(f.frame()); });
  EXPECT_EQ(later.find("this PoseEstimator failed earlier and cannot be used again "
                       "(vkWaitForFences timed out after 0 ms"),
            0u)
      << later;
  EXPECT_THROW(est.poll(t), StateError);
}

TEST_F(EstimatorAsync, OptionsOutOfRangeAreRefused) {
  for (int n : {0, 5}) {
    EstimatorOptions o = keep_all_poses();
    o.frames_in_flight = n;
    EXPECT_EQ(error_of([&] { make_tiny_estimator(o); }),
              "frames_in_flight = " + std::to_string(n) + " must be 1 to 4");
  }
  EstimatorOptions o = keep_all_poses();
  o.max_frame_pixels = 0;
  EXPECT_EQ(error_of([&] { make_tiny_estimator(o); }).find("max_frame_pixels = 0 must be 1 to "),
            0u);
}

}  // namespace
}  // namespace pvn3d::test
