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

// Throws FileError naming `source` and the field: missing or non-finite intrinsics, non-positive
// focal lengths or depth_scale, an implausible depth_scale (outside kMinUnitsPerMetre ..
// kMaxUnitsPerMetre once converted), a cam_K that is not 9 numbers or not a pinhole matrix
// (zero skew, last row 0 0 1), `width` without `height` or the reverse.
CameraFile parse_camera_json(const nlohmann::json& j, const std::string& source);
CameraFile read_camera_json(const std::string& path);

// What a plausible camera looks like, for values that are finite and positive but would make
// every pixel land at the horizon or beyond the Moon (fx = 1e-30, cx = 1e30, a depth scale of
// 1e-30 raw units per metre all used to give a "usable" frame with no object and no hint).
// Focal lengths: 0.01 to 100 times the image's longer side (fields of view of about 179 to 0.6
// degrees); the principal point: within one image size of the image; the depth scale: 1 (metres)
// to 1e6 (micrometres) raw units per metre.
constexpr double kMinFocalPerSide = 0.01, kMaxFocalPerSide = 100;
constexpr double kMinUnitsPerMetre = 1, kMaxUnitsPerMetre = 1e6;

// "" when the camera is plausible for a width x height image; otherwise what is wrong, naming
// the value and the expected range.
std::string implausible_camera(double fx, double fy, double cx, double cy, double units_per_metre,
                               int width, int height);

}  // namespace pvn3d
