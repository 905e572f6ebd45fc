// What the Python module's files share (python/): numpy arrays to pvn3d's images and
// intrinsics, and poses back to numpy.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "pvn3d/pose_estimator.h"

namespace pvn3d::python {

namespace py = pybind11;

// An image's pixels as the estimator takes them, and the array that owns them (the argument or
// its contiguous copy).
struct HostImage {
  py::array owner;
  int width = 0, height = 0, channels = 1;
  size_t row_stride = 0, bytes = 0;
  const void* data = nullptr;
};

// `what` names the argument in messages. `channels` 0: a 2-D array; else 3-D with one of them.
template <typename T>
inline HostImage host_image(py::array a, const char* what, bool color) {
  if (!py::isinstance<py::array_t<T>>(a))
    throw py::type_error(std::string(what) + " must be a numpy array of " +
                         py::str(py::dtype::of<T>()).cast<std::string>() + ", not " +
                         py::str(a.dtype()).cast<std::string>());
  const py::ssize_t want_dims = color ? 3 : 2;
  if (a.ndim() != want_dims)
    throw std::invalid_argument(
        std::string(what) + " must have " + std::to_string(want_dims) + " dimensions (" +
        (color ? "height, width, 3 or 4" : "height, width") + "), not " + std::to_string(a.ndim()));
  const py::ssize_t channels = color ? a.shape(2) : 1;
  if (color && channels != 3 && channels != 4)
    throw std::invalid_argument(std::string(what) +
                                " must have 3 (RGB) or 4 (RGBA) channels, not " +
                                std::to_string(channels));
  const py::ssize_t item = static_cast<py::ssize_t>(sizeof(T));
  const py::ssize_t pixel = a.strides(1);
  const bool rows_packed =
      (color ? a.strides(2) == item && pixel == channels * item : pixel == item) &&
      a.strides(0) >= a.shape(1) * channels * item && a.strides(0) % item == 0;
  HostImage im;
  im.owner = rows_packed ? a : py::array(py::array_t<T, py::array::c_style>(a));
  im.height = static_cast<int>(a.shape(0));
  im.width = static_cast<int>(a.shape(1));
  im.channels = static_cast<int>(channels);
  im.row_stride = static_cast<size_t>(im.owner.strides(0));
  im.bytes = im.height > 0 ? (im.height - 1) * im.row_stride + im.width * channels * sizeof(T) : 0;
  im.data = im.owner.data();
  return im;
}

inline pvn3d::CameraIntrinsics intrinsics(py::object k) {
  const py::array_t<double> a = py::array_t<double, py::array::forcecast>::ensure(k);
  if (!a) throw py::type_error("K must be a 3x3 matrix or (fx, fy, cx, cy)");
  if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3)
    return {static_cast<float>(a.at(0, 0)), static_cast<float>(a.at(1, 1)),
            static_cast<float>(a.at(0, 2)), static_cast<float>(a.at(1, 2))};
  if (a.ndim() == 1 && a.shape(0) == 4)
    return {static_cast<float>(a.at(0)), static_cast<float>(a.at(1)), static_cast<float>(a.at(2)),
            static_cast<float>(a.at(3))};
  throw std::invalid_argument("K must be a 3x3 matrix or (fx, fy, cx, cy)");
}

// The frame and the arrays that own its memory (kept alive while the estimator reads them).
struct HostFrame {
  HostImage color, depth;
  pvn3d::Frame frame;
};

inline HostFrame host_frame(py::array rgb, py::array depth, py::object k, float depth_scale) {
  HostFrame f;
  f.color = host_image<uint8_t>(rgb, "rgb", true);
  f.frame.color = {f.color.width,
                   f.color.height,
                   {static_cast<const uint8_t*>(f.color.data), f.color.bytes},
                   f.color.channels == 4 ? pvn3d::ColorFormat::kRgba8 : pvn3d::ColorFormat::kRgb8,
                   f.color.row_stride};
  if (py::isinstance<py::array_t<float>>(depth)) {
    f.depth = host_image<float>(depth, "depth", false);
    f.frame.depth = pvn3d::DepthImage::from_floats(
        f.depth.width, f.depth.height,
        {static_cast<const float*>(f.depth.data), f.depth.bytes / sizeof(float)},
        f.depth.row_stride);
  } else {
    f.depth = host_image<uint16_t>(depth, "depth", false);
    f.frame.depth = {f.depth.width,
                     f.depth.height,
                     {static_cast<const uint16_t*>(f.depth.data), f.depth.bytes / sizeof(uint16_t)},
                     f.depth.row_stride};
  }
  f.frame.camera = intrinsics(k);
  f.frame.depth_scale = depth_scale;
  return f;
}

inline py::array_t<double> matrix(const std::array<std::array<double, 3>, 3>& m) {
  py::array_t<double> a({3, 3});
  auto v = a.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      v(i, j) = m[i][j];
  return a;
}

inline py::array_t<double> vector3(const std::array<double, 3>& x) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i)
    a.mutable_at(i) = x[i];
  return a;
}

inline py::array_t<double> points(const std::vector<std::array<double, 3>>& p) {
  py::array_t<double> a({static_cast<py::ssize_t>(p.size()), py::ssize_t{3}});
  auto v = a.mutable_unchecked<2>();
  for (size_t i = 0; i < p.size(); ++i)
    for (int j = 0; j < 3; ++j)
      v(static_cast<py::ssize_t>(i), j) = p[i][j];
  return a;
}

// Registers pvn3d.Tracker, TrackedObject and TrackResult (python/tracker_binding.cpp).
void bind_tracker(py::module_& m);

}  // namespace pvn3d::python
