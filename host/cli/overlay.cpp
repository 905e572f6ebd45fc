#include "host/cli/overlay.h"

#include <array>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/cli/cli_options.h"
#include "host/io/file_error.h"

namespace pvn3d::cli {

namespace {

// A distinct colour per class (BGR for OpenCV).
cv::Scalar class_colour(int class_id) {
  static const std::array<cv::Scalar, 8> colours = {
      cv::Scalar(0, 200, 255),   cv::Scalar(255, 128, 0), cv::Scalar(80, 220, 80),
      cv::Scalar(200, 80, 255),  cv::Scalar(0, 80, 255),  cv::Scalar(255, 255, 0),
      cv::Scalar(160, 160, 255), cv::Scalar(255, 80, 160)};
  return colours[static_cast<size_t>(class_id) % colours.size()];
}

struct Projector {
  const CameraIntrinsics& k;
  const ObjectPose& o;
  // Object-frame point to pixel; false when it is behind the camera.
  bool operator()(const std::array<float, 3>& p, cv::Point& out) const {
    double c[3];
    for (int i = 0; i < 3; ++i)
      c[i] = o.rotation[i][0] * p[0] + o.rotation[i][1] * p[1] + o.rotation[i][2] * p[2] +
             o.translation[i];
    if (c[2] <= 1e-3) return false;
    out = cv::Point(static_cast<int>(std::lround(k.fx * c[0] / c[2] + k.cx)),
                    static_cast<int>(std::lround(k.fy * c[1] / c[2] + k.cy)));
    return true;
  }
};

}  // namespace

std::vector<uint8_t> encode_overlay(const std::string& path, const ColorImage& rgb,
                                    const CameraIntrinsics& k,
                                    const std::vector<ObjectPose>& objects,
                                    const std::vector<ObjectSummary>& info) {
  cv::Mat rgb_mat(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.pixels.data()));
  cv::Mat img;
  cv::cvtColor(rgb_mat, img, cv::COLOR_RGB2BGR);
  const int thick = std::max(1, rgb.width / 320);
  for (const ObjectPose& o : objects) {
    const ObjectSummary& obj = info.at(static_cast<size_t>(o.class_id - 1));
    const Projector project{k, o};
    const cv::Scalar colour = class_colour(o.class_id);
    // Corners are the axis-aligned box, ordered by (x, y, z) sign; join those differing in one.
    std::array<cv::Point, 8> px;
    std::array<bool, 8> ok{};
    for (int i = 0; i < 8; ++i)
      ok[i] = project(obj.corners[i], px[i]);
    for (int i = 0; i < 8; ++i)
      for (int j = i + 1; j < 8; ++j) {
        int differing = 0;
        for (int a = 0; a < 3; ++a)
          differing += obj.corners[i][a] != obj.corners[j][a];
        if (differing == 1 && ok[i] && ok[j])
          cv::line(img, px[i], px[j], colour, thick, cv::LINE_AA);
      }
    // Axes from the centre, half the radius long: x red, y green, z blue.
    cv::Point origin;
    if (project(obj.center, origin)) {
      const float len = obj.radius * 0.5f;
      const std::array<cv::Scalar, 3> axis_colour = {cv::Scalar(0, 0, 255), cv::Scalar(0, 255, 0),
                                                     cv::Scalar(255, 0, 0)};
      for (int a = 0; a < 3; ++a) {
        std::array<float, 3> tip = obj.center;
        tip[a] += len;
        cv::Point end;
        if (project(tip, end)) cv::line(img, origin, end, axis_colour[a], thick, cv::LINE_AA);
      }
      cv::putText(img, o.class_name, origin + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                  0.4 * thick, colour, thick, cv::LINE_AA);
    }
  }
  std::vector<uchar> encoded;
  if (!cv::imencode(std::filesystem::path(path).extension().string(), img, encoded))
    throw FileError(path, "OpenCV cannot encode the overlay image");
  return encoded;
}

void check_overlay_path(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty() || !cv::haveImageWriter(path))
    throw UsageError(
        "--overlay",
        "'" + path + "': " +
            (ext.empty() ? "no extension" : "'" + ext + "' is not an image type OpenCV writes") +
            "; name a .png or .jpg file");
}

}  // namespace pvn3d::cli
