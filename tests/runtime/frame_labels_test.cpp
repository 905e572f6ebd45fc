// Voting within labels that come with the frame (EstimatorOptions::labels_from_frame, `pvn3d eval
// --gt-masks`) on the committed 64 x 48 frame: with every valid pixel sampled (the first few in
// raster order twice, wrap padding to a point count the network's buffers align) and voting that
// keeps every point of a class (no mask refinement, no centre filter), each class's pose is made
// of exactly the valid pixels the label image gives it, counted here from the images; a label
// image of background gives no pose; bad label images are refused with the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "host/model_file.h"
#include "tests/support/device_test.h"
#include "tests/support/error_of.h"
#include "tests/support/estimator_fixture.h"

namespace pvn3d::test {
namespace {

// A tiny random model whose voting uses every point of a class (LineMOD's rule).
std::string all_points_model_path() {
  static const std::string path = [] {
    Model m = make_random_model(NetworkConfig::tiny(6), 23);
    m.voting.refine_mask = false;
    m.voting.use_center_filter = false;
    const auto p = std::filesystem::temp_directory_path() /
                   ("pvn3d_frame_labels_" + std::to_string(::getpid()) + ".pvn3d");
    save_model(m, p.string());
    return p.string();
  }();
  return path;
}

class FrameLabels : public DeviceTest {
 protected:
  // Every valid depth pixel sampled: M of them, N = M rounded up to a multiple of 64 points
  // (an odd N misaligns the network's buffers), so the first N - M valid pixels in raster order
  // are taken twice (kernels/sample_points.h).
  static int points(const TinyFrame& f) { return (valid_pixels(f) + 63) / 64 * 64; }
  PoseEstimator make(const TinyFrame& f, bool labels_from_frame = true) {
    EstimatorOptions o = keep_all_poses();
    o.labels_from_frame = labels_from_frame;
    o.num_points = points(f);
    return PoseEstimator(all_points_model_path(), o, shared_device());
  }
  static int valid_pixels(const TinyFrame& f) {
    int n = 0;
    for (uint16_t d : f.depth.data)
      n += d > 0;
    return n;
  }
};

TEST_F(FrameLabels, EachClassVotesWithExactlyItsLabelledPixels) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make(f);
  // Class 2 on the left 20 columns, class 4 on the bottom-right quarter, background elsewhere.
  std::vector<uint16_t> labels(static_cast<size_t>(f.rgb.width * f.rgb.height), 0);
  std::map<int, int> want;  // class -> samples of the valid pixels labelled with it
  const int twice = points(f) - valid_pixels(f);
  int rank = 0;  // of the valid pixel in raster order
  for (int y = 0; y < f.rgb.height; ++y)
    for (int x = 0; x < f.rgb.width; ++x) {
      const size_t i = static_cast<size_t>(y * f.rgb.width + x);
      const uint16_t c = x < 20 ? 2 : (x >= 44 && y >= 24 ? 4 : 0);
      labels[i] = c;
      if (f.depth.data[i] == 0) continue;
      if (c != 0) want[c] += rank < twice ? 2 : 1;
      ++rank;
    }
  ASSERT_EQ(want.size(), 2u);
  Frame frame = f.frame();
  frame.labels = {f.rgb.width, f.rgb.height, labels};
  const FrameResult r = est.estimate(frame);
  ASSERT_TRUE(r.usable) << r.reason;
  std::map<int, int> got;
  for (const ObjectPose& o : r.objects) {
    got[o.class_id] = o.points;
    EXPECT_EQ(o.inliers, o.points) << "class " << o.class_id << ": every point votes";
  }
  EXPECT_EQ(got, want);

  // The network's own segmentation on the same frame assigns the points otherwise.
  PoseEstimator predicted = make(f, false);
  std::map<int, int> by_network;
  for (const ObjectPose& o : predicted.estimate(f.frame()).objects)
    by_network[o.class_id] = o.points;
  EXPECT_NE(by_network, want);
}

TEST_F(FrameLabels, ABackgroundLabelImageGivesNoPose) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make(f);
  const std::vector<uint16_t> labels(static_cast<size_t>(f.rgb.width * f.rgb.height), 0);
  Frame frame = f.frame();
  frame.labels = {f.rgb.width, f.rgb.height, labels};
  const FrameResult r = est.estimate(frame);
  EXPECT_TRUE(r.usable) << r.reason;
  EXPECT_TRUE(r.objects.empty());
  EXPECT_EQ(r.low_confidence, 0);
}

TEST_F(FrameLabels, BadLabelImagesAreRefusedWithTheReason) {
  const TinyFrame f = TinyFrame::load();
  PoseEstimator est = make(f);
  const int w = f.rgb.width, h = f.rgb.height;
  std::vector<uint16_t> labels(static_cast<size_t>(w * h), 1);
  Frame frame = f.frame();
  EXPECT_NE(error_of([&] { est.estimate(frame); }).find("has no label image"), std::string::npos);
  labels[static_cast<size_t>(3 * w + 5)] = 6;
  frame.labels = {w, h, labels};
  EXPECT_NE(error_of([&] {
              est.estimate(frame);
            }).find("pixel (5, 3) is class 6, the model has classes 0 to 5"),
            std::string::npos);
  labels[static_cast<size_t>(3 * w + 5)] = 1;
  frame.labels = {w - 1, h, labels};
  EXPECT_NE(error_of([&] { est.estimate(frame); }).find("the label image is 63 x 48"),
            std::string::npos);
  frame.labels = {w, h, std::span<const uint16_t>(labels).first(labels.size() - 1)};
  EXPECT_NE(error_of([&] { est.estimate(frame); }).find("the label image holds"),
            std::string::npos);
  // After the refusals the estimator still works.
  frame.labels = {w, h, labels};
  EXPECT_TRUE(est.estimate(frame).usable);

  PoseEstimator without = make(f, false);
  EXPECT_NE(error_of([&] { without.estimate(frame); }).find("labels_from_frame is off"),
            std::string::npos);
}

}  // namespace
}  // namespace pvn3d::test
