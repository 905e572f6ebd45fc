#include "host/io/camera_json.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "host/io/file_error.h"

#include "host/io/json_fields.h"

namespace pvn3d {

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw FileError(source, what);
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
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
    // Checked here, in the file's own unit, before it is converted (1e-300 mm would become an
    // infinite number of units per metre).
    const double upm = 1000.0 / mm_per_unit;
    if (!(upm >= kMinUnitsPerMetre && upm <= kMaxUnitsPerMetre))
      fail(source, "'depth_scale' = " + number(mm_per_unit) +
                       " millimetres per depth unit is implausible (expected " +
                       number(1000.0 / kMaxUnitsPerMetre) + " to " +
                       number(1000.0 / kMinUnitsPerMetre) + "; YCB-Video 0.1, LineMOD 1)");
    c.units_per_metre = static_cast<float>(upm);
  }
  for (const char* key : {"width", "height"}) {
    if (!j.contains(key)) continue;
    const int v = static_cast<int>(json_integer(j[key], source, key, 1, 1 << 16));
    (std::string(key) == "width" ? c.width : c.height) = v;
  }
  if (c.width.has_value() != c.height.has_value())
    fail(source, std::string("'") + (c.width ? "width" : "height") + "' without '" +
                     (c.width ? "height" : "width") + "': give both or neither");
  return c;
}

CameraFile read_camera_json(const std::string& path) {
  return parse_camera_json(read_json_file(path), path);
}

std::string implausible_camera(double fx, double fy, double cx, double cy, double units_per_metre,
                               int width, int height) {
  const double side = std::max(width, height);
  const double f_lo = kMinFocalPerSide * side, f_hi = kMaxFocalPerSide * side;
  const std::string image =
      " for a " + std::to_string(width) + " x " + std::to_string(height) + " image";
  for (auto [name, f] : {std::pair{"fx", fx}, std::pair{"fy", fy}})
    if (!(f >= f_lo && f <= f_hi))
      return std::string(name) + " = " + number(f) + " pixels is implausible" + image +
             " (expected " + number(f_lo) + " to " + number(f_hi) +
             ": a field of view between about 0.6 and 179 degrees)";
  for (auto [name, v, size] : {std::tuple{"cx", cx, width}, std::tuple{"cy", cy, height}})
    if (!(v >= -size && v <= 2.0 * size))
      return std::string(name) + " = " + number(v) + " is far outside the image" + image +
             " (expected " + number(-size) + " to " + number(2.0 * size) +
             "; the principal point is normally near the centre)";
  if (!(units_per_metre >= kMinUnitsPerMetre && units_per_metre <= kMaxUnitsPerMetre))
    return "the depth scale " + number(units_per_metre) +
           " raw units per metre is implausible (expected " + number(kMinUnitsPerMetre) + " to " +
           number(kMaxUnitsPerMetre) + "; millimetres 1000, YCB-Video 10000)";
  return "";
}

}  // namespace pvn3d
