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
