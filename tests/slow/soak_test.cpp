// Soak: 1,000 frames through one estimator, with device memory (pvn3d's own accounting) and host
// memory (resident set) measured after warm-up and at the end; and two estimators on two threads
// sharing one device give exactly the poses one estimator gives alone.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <thread>

#include "host/io/camera_json.h"
#include "host/io/image_io.h"
#include "host/model_file.h"
#include "pvn3d/pose_estimator.h"
#include "runtime/context.h"
#include "tests/support/device_test.h"
#include "tests/support/golden.h"

namespace pvn3d::test {
namespace {

// Growth allowed over 900 frames after warm-up. The estimator allocates nothing per frame; the
// bound leaves room for the allocator's and the driver's own caches, which settle early.
constexpr size_t kMaxRssGrowthBytes = 8u << 20;

size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return pages_resident * static_cast<size_t>(::sysconf(_SC_PAGESIZE));
}

struct Frame {
  Image8 rgb;
  Image16 depth;
  CameraFile camera;
  ColorImage rgb_view() const { return {rgb.width, rgb.height, rgb.data}; }
  DepthImage depth_view() const { return {depth.width, depth.height, depth.data}; }
  CameraIntrinsics k() const { return {camera.fx, camera.fy, camera.cx, camera.cy}; }
};

Frame load_frame() {
  const auto dir = test_data_dir("frame_tiny");
  return {read_image8((dir / "rgb.png").string(), 3), read_png16((dir / "depth.png").string()),
          read_camera_json((dir / "camera.json").string())};
}

std::string model_path() {
  static const std::string path = [] {
    const auto p = std::filesystem::temp_directory_path() /
                   ("pvn3d_soak_" + std::to_string(::getpid()) + ".pvn3d");
    save_model(make_random_model(NetworkConfig::tiny(6), 5), p.string());
    return p.string();
  }();
  return path;
}

bool same_poses(const FrameResult& a, const FrameResult& b) {
  if (a.objects.size() != b.objects.size()) return false;
  for (size_t i = 0; i < a.objects.size(); ++i)
    if (a.objects[i].class_id != b.objects[i].class_id ||
        a.objects[i].rotation != b.objects[i].rotation ||
        a.objects[i].translation != b.objects[i].translation)
      return false;
  return true;
}

TEST_F(DeviceTest, ThousandFramesDoNotGrowMemory) {
  const Frame f = load_frame();
  PoseEstimator est(model_path(), {}, shared_device());
  const float scale = *f.camera.units_per_metre;
  FrameResult first;
  for (int i = 0; i < 100; ++i)
    first = est.estimate(f.rgb_view(), f.depth_view(), f.k(), scale);
  const uint64_t device_start = ctx().device_memory_in_use();
  const size_t rss_start = resident_bytes();
  for (int i = 100; i < 1000; ++i) {
    const FrameResult r = est.estimate(f.rgb_view(), f.depth_view(), f.k(), scale);
    ASSERT_TRUE(same_poses(r, first)) << "frame " << i << " differs from frame 99";
  }
  const uint64_t device_end = ctx().device_memory_in_use();
  const size_t rss_end = resident_bytes();
  std::printf("[soak] device memory %llu -> %llu bytes, resident %zu -> %zu bytes\n",
              static_cast<unsigned long long>(device_start),
              static_cast<unsigned long long>(device_end), rss_start, rss_end);
  EXPECT_EQ(device_end, device_start);
  EXPECT_LE(rss_end, rss_start + kMaxRssGrowthBytes);
}

TEST_F(DeviceTest, TwoEstimatorsOnTwoThreadsMatchOne) {
  const Frame f = load_frame();
  const float scale = *f.camera.units_per_metre;
  FrameResult alone;
  {
    PoseEstimator est(model_path(), {}, shared_device());
    alone = est.estimate(f.rgb_view(), f.depth_view(), f.k(), scale);
  }
  ASSERT_TRUE(alone.usable);
  std::atomic<int> mismatches{0}, frames{0};
  auto worker = [&] {
    PoseEstimator est(model_path(), {}, shared_device());
    for (int i = 0; i < 25; ++i) {
      const FrameResult r = est.estimate(f.rgb_view(), f.depth_view(), f.k(), scale);
      if (!same_poses(r, alone)) ++mismatches;
      ++frames;
    }
  };
  std::thread a(worker), b(worker);
  a.join();
  b.join();
  EXPECT_EQ(frames.load(), 50);
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace pvn3d::test
