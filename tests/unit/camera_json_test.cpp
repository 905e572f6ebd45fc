// The camera file reader: both BOP forms, and every bad field refused by name.
#include "host/io/camera_json.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace pvn3d {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_camera_json(nlohmann::json::parse(text), "cam.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CameraJson, ReadsBopCameraJson) {
  const CameraFile c =
      parse_camera_json(nlohmann::json::parse(R"({"fx": 500, "fy": 501, "cx": 320.5, "cy": 240.25,
                                "depth_scale": 0.1, "width": 640, "height": 480})"),
                        "cam.json");
  EXPECT_FLOAT_EQ(c.fx, 500);
  EXPECT_FLOAT_EQ(c.fy, 501);
  EXPECT_FLOAT_EQ(c.cx, 320.5f);
  EXPECT_FLOAT_EQ(c.cy, 240.25f);
  ASSERT_TRUE(c.units_per_metre);
  EXPECT_FLOAT_EQ(*c.units_per_metre, 10000.0f);  // 0.1 mm per unit
  EXPECT_EQ(*c.width, 640);
  EXPECT_EQ(*c.height, 480);
}

TEST(CameraJson, ReadsASceneCameraEntry) {
  const CameraFile c = parse_camera_json(
      nlohmann::json::parse(R"({"cam_K": [572.4, 0, 325.3, 0, 573.6, 242.0, 0, 0, 1]})"), "s.json");
  EXPECT_FLOAT_EQ(c.fx, 572.4f);
  EXPECT_FLOAT_EQ(c.cy, 242.0f);
  EXPECT_FALSE(c.units_per_metre);
  EXPECT_FALSE(c.width);
}

TEST(CameraJson, RefusesBadFieldsByName) {
  EXPECT_NE(error_of(R"({"fy": 1, "cx": 1, "cy": 1})").find("'fx'"), std::string::npos);
  EXPECT_NE(error_of(R"({"fx": "500", "fy": 1, "cx": 1, "cy": 1})").find("fx"), std::string::npos);
  EXPECT_NE(error_of(R"({"fx": 0, "fy": 1, "cx": 1, "cy": 1})").find("must be positive"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"fx": -3, "fy": 1, "cx": 1, "cy": 1})").find("must be positive"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "depth_scale": 0})").find("depth_scale"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"cam_K": [1, 0, 2, 0, 1, 2, 0, 0]})").find("cam_K"), std::string::npos);
  EXPECT_NE(error_of(R"({"cam_K": [1, 0.5, 2, 0, 1, 2, 0, 0, 1]})").find("pinhole"),
            std::string::npos);
  EXPECT_NE(error_of(R"([1, 2, 3])").find("JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "width": 0})").find("width"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"fy": 1, "cx": 1, "cy": 1})").find("cam.json"), std::string::npos)
      << "errors name the file";
  EXPECT_EQ(error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1})"), "(accepted)");
}

}  // namespace
}  // namespace pvn3d

namespace pvn3d {
namespace {

TEST(CameraJson, WidthAndHeightComeTogether) {
  // `width` alone used to dereference the missing height; `height` alone was ignored.
  EXPECT_NE(error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "width": 640})")
                .find("cam.json: 'width' without 'height': give both or neither"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "height": 480})")
                .find("cam.json: 'height' without 'width': give both or neither"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "width": 640, "height": 480})"),
            "(accepted)");
}

// 1e-300 mm per unit became an infinite number of units per metre, shown only after the model had
// loaded and without the file's name; it is refused here, in the file's unit, by name.
TEST(CameraJson, AnImplausibleDepthScaleIsRefusedByName) {
  EXPECT_NE(error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "depth_scale": 1e-300})")
                .find("cam.json: 'depth_scale' = 1e-300 millimetres per depth unit is implausible "
                      "(expected 0.001 to 1000"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "depth_scale": 5000})").find("implausible"),
      std::string::npos);
  for (const char* ok : {"0.1", "1", "0.001", "1000"})
    EXPECT_EQ(
        error_of(std::string(R"({"fx": 1, "fy": 1, "cx": 1, "cy": 1, "depth_scale": )") + ok + "}"),
        "(accepted)")
        << ok;
}

// Finite, positive, absurd intrinsics gave `usable: true` with no object and no hint.
TEST(CameraJson, ImplausibleIntrinsicsAreNamedWithTheExpectedRange) {
  EXPECT_EQ(implausible_camera(1066.778, 1067.487, 312.987, 241.311, 10000, 640, 480), "")
      << "YCB-Video's K1";
  EXPECT_EQ(implausible_camera(572.411, 573.570, 325.261, 242.049, 1000, 640, 480), "")
      << "LineMOD's";
  EXPECT_EQ(implausible_camera(100, 100, 64, 48, 10000, 64, 48), "") << "the tiny frame's";
  const std::string f = implausible_camera(1e-30, 100, 32, 24, 1000, 64, 48);
  EXPECT_NE(f.find("fx = 1e-30 pixels is implausible for a 64 x 48 image (expected 0.64 to 6400"),
            std::string::npos)
      << f;
  EXPECT_NE(implausible_camera(100, 1e9, 32, 24, 1000, 64, 48).find("fy = 1e+09"),
            std::string::npos);
  const std::string c = implausible_camera(100, 100, 1e30, 24, 1000, 64, 48);
  EXPECT_NE(c.find("cx = 1e+30 is far outside the image for a 64 x 48 image (expected -64 to 128"),
            std::string::npos)
      << c;
  EXPECT_NE(implausible_camera(100, 100, 32, -100, 1000, 64, 48).find("cy = -100"),
            std::string::npos);
  const std::string d = implausible_camera(100, 100, 32, 24, 1e-30, 64, 48);
  EXPECT_NE(d.find("the depth scale 1e-30 raw units per metre is implausible (expected 1 to 1e+06"),
            std::string::npos)
      << d;
}

}  // namespace
}  // namespace pvn3d
