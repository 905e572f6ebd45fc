// The BOP reader on a generated mini dataset, on hand-written files, and on malformed ones.
#include "host/eval/bop_dataset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tests/support/mini_dataset.h"
#include "tests/support/temp_dir.h"

namespace pvn3d::bop {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string open_error(const std::string& root) {
  try {
    Dataset::open(root, "test");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(BopDataset, ReadsAGeneratedMiniDataset) {
  test::TempDir dir;
  const auto summary = test::make_mini_dataset(dir.path().string());
  const Dataset d = Dataset::open(dir.path().string(), "test");
  ASSERT_EQ(d.scenes().size(), 2u);  // 3 frames at 2 per scene
  EXPECT_EQ(d.frame_count(), 3u);
  EXPECT_EQ(d.scenes()[1].frames.size(), 1u);
  EXPECT_EQ(d.objects().size(), 5u);
  EXPECT_EQ(d.object_names().at(5), "clamp_xl");
  EXPECT_EQ(d.width(), 96);
  EXPECT_TRUE(d.objects().at(2).has_symmetry());   // the can
  EXPECT_FALSE(d.objects().at(1).has_symmetry());  // the box
  // The box is 100 x 60 x 150 mm: its diameter is the diagonal, its extent the sides.
  EXPECT_NEAR(d.objects().at(1).diameter_mm, std::sqrt(100.0 * 100 + 60 * 60 + 150 * 150), 1e-3);
  EXPECT_NEAR(d.objects().at(1).size_mm.z(), 150.0, 1e-3);
  EXPECT_NEAR(d.objects().at(1).min_mm.x(), -50.0, 1e-3);

  size_t instances = 0;
  for (const auto& scene : d.scenes()) {
    EXPECT_TRUE(scene.has_gt);
    EXPECT_TRUE(scene.has_gt_info);
    for (const auto& f : scene.frames) {
      // K1 scaled to 96 x 72: fx = 1066.778 * 96 / 640.
      EXPECT_NEAR(f.camera.K(0, 0), 1066.778 * 0.15, 1e-9);
      EXPECT_EQ(f.camera.depth_scale, 0.1);
      ASSERT_FALSE(f.rgb_path.empty());
      ASSERT_FALSE(f.depth_path.empty());
      ASSERT_EQ(f.gt_info.size(), f.gt.size());
      const Image8 rgb = d.load_rgb(f);
      EXPECT_EQ(rgb.width, 96);
      EXPECT_EQ(rgb.channels, 3);
      const auto depth = d.load_depth(f);
      for (size_t g = 0; g < f.gt.size(); ++g) {
        ++instances;
        const Image8 mask = d.load_mask_visib(f, g);
        long long count = 0;
        double depth_sum = 0;
        int with_depth = 0;
        for (size_t i = 0; i < mask.data.size(); ++i) {
          if (!mask.data[i]) continue;
          ++count;
          if (depth.metres[i] > 0) depth_sum += depth.metres[i], ++with_depth;
        }
        EXPECT_EQ(count, f.gt_info[g].px_count_visib);
        // Visible surface depth lies within the object's radius of its centre's depth.
        const double z = f.gt[g].t_m2c_mm.z() / 1000.0;
        const double radius = d.objects().at(f.gt[g].obj_id).diameter_mm / 2000.0;
        if (with_depth > 0) {
          EXPECT_NEAR(depth_sum / with_depth, z, radius);
        }
        EXPECT_GT(z, 0.3);
        EXPECT_LT(z, 1.5);
      }
    }
  }
  EXPECT_EQ(instances, summary.instances);
}

TEST(BopDataset, ToleratesMissingOptionalFiles) {
  test::TempDir dir;
  const fs::path s = dir.path() / "test" / "000003";
  write_text(s / "scene_camera.json",
             R"({"5": {"cam_K": [500, 0, 320, 0, 500, 240, 0, 0, 1]},
                 "2": {"cam_K": [500, 0, 320, 0, 500, 240, 0, 0, 1], "depth_scale": 0.1}})");
  fs::create_directories(dir.path() / "test" / "notes");  // not a scene folder: ignored
  const Dataset d = Dataset::open(dir.path().string(), "test");
  EXPECT_TRUE(d.objects().empty());
  ASSERT_EQ(d.scenes().size(), 1u);
  EXPECT_EQ(d.scenes()[0].scene_id, 3);
  EXPECT_FALSE(d.scenes()[0].has_gt);
  ASSERT_EQ(d.scenes()[0].frames.size(), 2u);
  EXPECT_EQ(d.scenes()[0].frames[0].im_id, 2);  // ascending
  EXPECT_EQ(d.scenes()[0].frames[0].camera.depth_scale, 0.1);
  EXPECT_EQ(d.scenes()[0].frames[1].camera.depth_scale, 1.0);  // BOP's default
  EXPECT_TRUE(d.scenes()[0].frames[0].rgb_path.empty());
  EXPECT_THROW(d.load_rgb(d.scenes()[0].frames[0]), std::runtime_error);
}

struct Malformed {
  const char* file;
  const char* text;
  const char* expect;  // a part of the error message
};

void PrintTo(const Malformed& m, std::ostream* os) {
  *os << m.file << " -> " << m.expect;
}

class BopMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(BopMalformed, NamesTheFileAndField) {
  test::TempDir dir;
  const fs::path s = dir.path() / "test" / "000000";
  write_text(s / "scene_camera.json", R"({"0": {"cam_K": [500, 0, 320, 0, 500, 240, 0, 0, 1]}})");
  write_text(s / "scene_gt.json",
             R"({"0": [{"obj_id": 1, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                        "cam_t_m2c": [0, 0, 800]}]})");
  write_text(dir.path() / "models" / "models_info.json", R"({"1": {"diameter": 100}})");
  const Malformed& m = GetParam();
  write_text(
      std::string(m.file) == "models_info.json" ? dir.path() / "models" / m.file : s / m.file,
      m.text);
  const std::string e = open_error(dir.path().string());
  EXPECT_NE(e.find(m.file), std::string::npos) << e;
  EXPECT_NE(e.find(m.expect), std::string::npos) << e;
}

INSTANTIATE_TEST_SUITE_P(
    Files, BopMalformed,
    ::testing::Values(
        Malformed{"scene_gt.json", R"({"0": [{"obj_id": 1, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0],
                   "cam_t_m2c": [0, 0, 800]}]})",
                  "image 0, instance 0: 'cam_R_m2c': expected 9 numbers, got 8"},
        Malformed{"scene_gt.json", R"({"0": [{"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                   "cam_t_m2c": [0, 0, 800]}]})",
                  "'obj_id': missing field"},
        Malformed{"scene_gt.json", R"({"0": [{"obj_id": 1, "cam_R_m2c": [2, 0, 0, 0, 1, 0, 0, 0, 1],
                   "cam_t_m2c": [0, 0, 800]}]})",
                  "'cam_R_m2c': not a rotation matrix"},
        Malformed{"scene_gt.json",
                  R"({"0": [{"obj_id": 1.5, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                   "cam_t_m2c": [0, 0, "800"]}]})",
                  "'obj_id': expected an integer"},
        Malformed{"scene_gt.json", R"({"0": [{"obj_id": 1, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                   "cam_t_m2c": [0, 0, "800"]}]})",
                  "'cam_t_m2c[2]': expected a number, got string"},
        Malformed{"scene_gt.json", R"({"7": []})", "image 7 is not in scene_camera.json"},
        Malformed{"scene_gt.json", "{\"0\": [}", "not valid JSON"},
        Malformed{"scene_camera.json", R"({"0": {"cam_K": [500, 0, 320, 0, 500, 240, 0, 0, 1],
                   "depth_scale": -1}})",
                  "'depth_scale': must be > 0"},
        Malformed{"scene_camera.json", R"({"x1": {"cam_K": [500, 0, 320, 0, 500, 240, 0, 0, 1]}})",
                  "key 'x1' is not an id"},
        Malformed{"scene_camera.json", R"({"0": {}})", "image 0: 'cam_K': missing field"},
        Malformed{"scene_gt_info.json", R"({"0": [{"bbox_obj": [1, 2, 3, 4]}]})",
                  "'bbox_visib': missing field"},
        Malformed{"scene_gt_info.json", R"({"0": []})",
                  "expected a list of 1 entries (one per scene_gt.json instance)"},
        Malformed{"scene_gt_info.json",
                  R"({"0": [{"bbox_obj": [1, 2, 3, 4], "bbox_visib": [1, 2, -3, 4],
                   "px_count_all": 1, "px_count_valid": 1, "px_count_visib": 1, "visib_fract": 1}]})",
                  "'bbox_visib': negative width or height"},
        Malformed{"models_info.json", R"({"1": {"diameter": 0}})", "'diameter': must be > 0"},
        Malformed{"models_info.json", R"({"1": {"diameter": 10, "min_x": 0}})",
                  "must all be present or none"},
        Malformed{"models_info.json",
                  R"({"1": {"diameter": 10, "symmetries_continuous": [{"axis": [0, 0, 1]}]}})",
                  "symmetries_continuous[0]: 'offset': missing field"}));

TEST(BopDataset, MissingSplitOrSceneCamera) {
  test::TempDir dir;
  EXPECT_NE(open_error(dir.path().string()).find("no such split folder"), std::string::npos);
  fs::create_directories(dir.path() / "test" / "000001");
  EXPECT_NE(open_error(dir.path().string()).find("scene_camera.json: missing"), std::string::npos);
}

TEST(BopDataset, ImageSizeDisagreeingWithCameraJsonIsRefused) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  write_text(dir.path() / "camera.json", R"({"width": 640, "height": 480})");
  const Dataset d = Dataset::open(dir.path().string(), "test");
  try {
    d.load_depth(d.scenes()[0].frames[0]);
    FAIL() << "a 96 x 72 depth image passed as 640 x 480";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("image is 96x72, camera.json says 640x480"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pvn3d::bop
