// What the estimator tests share: the committed 64 x 48 frame (tests/data/frame_tiny, made by
// `pvn3d synth --frames 1 --seed 3 --width 64 --height 48`), a tiny random-weight model written
// once per process, estimators on the shared validated device, and an exact comparison of poses.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <string>

#include "host/io/camera_json.h"
#include "host/io/image_io.h"
#include "host/model_file.h"
#include "pvn3d/pose_estimator.h"
#include "tests/support/device_test.h"
#include "tests/support/golden.h"

namespace pvn3d::test {

struct TinyFrame {
  Image8 rgb;
  Image16 depth;
  CameraFile camera;

  static TinyFrame load() {
    const auto dir = test_data_dir("frame_tiny");
    return {read_image8((dir / "rgb.png").string(), 3), read_png16((dir / "depth.png").string()),
            read_camera_json((dir / "camera.json").string())};
  }
  ColorImage rgb_view() const { return {rgb.width, rgb.height, rgb.data}; }
  DepthImage depth_view() const { return {depth.width, depth.height, depth.data}; }
  CameraIntrinsics k() const { return {camera.fx, camera.fy, camera.cx, camera.cy}; }
  float scale() const { return *camera.units_per_metre; }
  Frame frame() const { return {rgb_view(), depth_view(), k(), scale()}; }
};

// Written once per process under a unique name: tests run in parallel processes.
inline std::string tiny_model_path() {
  static const std::string path = [] {
    const auto p = std::filesystem::temp_directory_path() /
                   ("pvn3d_estimator_test_" + std::to_string(::getpid()) + ".pvn3d");
    save_model(make_random_model(NetworkConfig::tiny(6), 11), p.string());
    return p.string();
  }();
  return path;
}

// Random weights give poses of no confidence: keep them all, so that there are poses to check.
inline EstimatorOptions keep_all_poses() {
  EstimatorOptions o;
  o.min_confidence = 0;
  return o;
}

inline PoseEstimator make_tiny_estimator(const EstimatorOptions& options = keep_all_poses()) {
  return PoseEstimator(tiny_model_path(), options, shared_device());
}

// The same objects with bit-identical poses.
inline void expect_same_poses(const FrameResult& got, const FrameResult& want) {
  EXPECT_EQ(got.usable, want.usable);
  EXPECT_EQ(got.valid_points, want.valid_points);
  ASSERT_EQ(got.objects.size(), want.objects.size());
  for (size_t o = 0; o < got.objects.size(); ++o) {
    EXPECT_EQ(got.objects[o].class_id, want.objects[o].class_id);
    EXPECT_EQ(got.objects[o].rotation, want.objects[o].rotation);
    EXPECT_EQ(got.objects[o].translation, want.objects[o].translation);
    EXPECT_EQ(got.objects[o].inliers, want.objects[o].inliers);
  }
}

}  // namespace pvn3d::test
