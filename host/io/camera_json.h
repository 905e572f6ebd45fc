// The camera file `pvn3d estimate --camera` reads: BOP's camera.json ({"fx", "fy", "cx", "cy",
// "depth_scale", "width", "height"}) or one entry of a BOP scene_camera.json ({"cam_K": [9
// numbers, row-major], "depth_scale"}). BOP's depth_scale is millimetres per raw depth unit;
// PVN3D's (what PoseEstimator takes) is raw units per metre = 1000 / depth_scale.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

namespace pvn3d {

struct CameraFile {
  float fx = 0, fy = 0, cx = 0, cy = 0;
  std::optional<float> units_per_metre;  // from depth_scale, when the file has one
  std::optional<int> width, height;      // when the file has them
};

// Throws std::runtime_error naming `source` and the field: missing or non-finite intrinsics,
// non-positive focal lengths or depth_scale, a cam_K that is not 9 numbers or not a pinhole
// matrix (zero skew, last row 0 0 1).
CameraFile parse_camera_json(const nlohmann::json& j, const std::string& source);
CameraFile read_camera_json(const std::string& path);

}  // namespace pvn3d
