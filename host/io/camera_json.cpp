#include "host/io/camera_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "host/io/json_fields.h"

namespace pvn3d {

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

}  // namespace

CameraFile parse_camera_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) fail(source, "the camera must be a JSON object");
  CameraFile c;
  if (j.contains("cam_K")) {
    const std::vector<double> k = json_numbers(j["cam_K"], 9, source, "cam_K");
    if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
      fail(source, "'cam_K' must be a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1]");
    c.fx = static_cast<float>(k[0]);
    c.cx = static_cast<float>(k[2]);
    c.fy = static_cast<float>(k[4]);
    c.cy = static_cast<float>(k[5]);
  } else {
    c.fx = static_cast<float>(json_number(json_field(j, "fx", source), source, "fx"));
    c.fy = static_cast<float>(json_number(json_field(j, "fy", source), source, "fy"));
    c.cx = static_cast<float>(json_number(json_field(j, "cx", source), source, "cx"));
    c.cy = static_cast<float>(json_number(json_field(j, "cy", source), source, "cy"));
  }
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
    fail(source, "focal lengths fx = " + std::to_string(c.fx) + ", fy = " + std::to_string(c.fy) +
                     " must be positive");
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy)) fail(source, "cx and cy must be finite");
  if (j.contains("depth_scale")) {
    const double mm_per_unit = json_number(j["depth_scale"], source, "depth_scale");
    if (!(mm_per_unit > 0)) fail(source, "'depth_scale' must be positive (millimetres per unit)");
    c.units_per_metre = static_cast<float>(1000.0 / mm_per_unit);
  }
  for (const char* key : {"width", "height"}) {
    if (!j.contains(key)) continue;
    const int v = static_cast<int>(json_integer(j[key], source, key, 1, 1 << 16));
    (std::string(key) == "width" ? c.width : c.height) = v;
  }
  return c;
}

CameraFile read_camera_json(const std::string& path) {
  return parse_camera_json(read_json_file(path), path);
}

}  // namespace pvn3d
