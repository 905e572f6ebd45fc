// The Python module `pvn3d` (pybind11): PoseEstimator as pvn3d.Estimator, numpy arrays in and
// out, pvn3d's errors as Python exceptions with the same messages (python/README.md).
//
//   est = pvn3d.Estimator("model.pvn3d", device="", multi_instance=False, min_confidence=0.2)
//   r = est.estimate(rgb, depth, K, depth_scale)   # uint8 HxWx3 (or x4: RGBA), uint16 / float32
//   for o in r.objects: o.class_name, o.rotation (3x3), o.translation (3,)
//
// Arrays of any strides are taken as they lie when their rows are contiguous (a crop of a larger
// image is a row stride); others (a flipped or transposed view) are copied first. The GIL is
// released while the device works, so estimators on other Python threads run meanwhile.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>

#include "pvn3d/pose_estimator.h"

namespace py = pybind11;

namespace {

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
HostImage host_image(py::array a, const char* what, bool color) {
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

pvn3d::CameraIntrinsics intrinsics(py::object k) {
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

HostFrame host_frame(py::array rgb, py::array depth, py::object k, float depth_scale) {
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

py::array_t<double> matrix(const std::array<std::array<double, 3>, 3>& m) {
  py::array_t<double> a({3, 3});
  auto v = a.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      v(i, j) = m[i][j];
  return a;
}

py::array_t<double> vector3(const std::array<double, 3>& x) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i)
    a.mutable_at(i) = x[i];
  return a;
}

py::array_t<double> points(const std::vector<std::array<double, 3>>& p) {
  py::array_t<double> a({static_cast<py::ssize_t>(p.size()), py::ssize_t{3}});
  auto v = a.mutable_unchecked<2>();
  for (size_t i = 0; i < p.size(); ++i)
    for (int j = 0; j < 3; ++j)
      v(static_cast<py::ssize_t>(i), j) = p[i][j];
  return a;
}

}  // namespace

PYBIND11_MODULE(pvn3d, m) {
  m.doc() = "PVN3D 6DoF pose estimation on Vulkan compute shaders (pvn3d-vk)";
  m.attr("__version__") = pvn3d::version();
  m.attr("DEFAULT_MIN_CONFIDENCE") = pvn3d::kDefaultMinConfidence;

  // pvn3d.Error is a RuntimeError; the others derive from it. Arguments that break a rule raise
  // ValueError (std::invalid_argument), wrong types TypeError.
  static py::exception<pvn3d::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<pvn3d::ModelError> model_error(m, "ModelError", error.ptr());
  static py::exception<pvn3d::FileError> file_error(m, "FileError", error.ptr());
  static py::exception<pvn3d::VulkanError> vulkan_error(m, "VulkanError", error.ptr());
  static py::exception<pvn3d::GraphError> graph_error(m, "GraphError", error.ptr());
  static py::exception<pvn3d::StateError> state_error(m, "StateError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pvn3d::ModelError& e) {
      model_error(e.what());
    } catch (const pvn3d::FileError& e) {
      file_error(e.what());
    } catch (const pvn3d::VulkanError& e) {
      vulkan_error(e.what());
    } catch (const pvn3d::GraphError& e) {
      graph_error(e.what());
    } catch (const pvn3d::StateError& e) {
      state_error(e.what());
    } catch (const pvn3d::Error& e) {
      error(e.what());
    }
  });

  py::class_<pvn3d::ObjectPose>(m, "ObjectPose")
      .def_readonly("class_id", &pvn3d::ObjectPose::class_id)
      .def_readonly("class_name", &pvn3d::ObjectPose::class_name)
      .def_readonly("instance", &pvn3d::ObjectPose::instance)
      .def_property_readonly("rotation",
                             [](const pvn3d::ObjectPose& o) { return matrix(o.rotation); })
      .def_property_readonly("translation",
                             [](const pvn3d::ObjectPose& o) { return vector3(o.translation); })
      .def_property_readonly("center", [](const pvn3d::ObjectPose& o) { return vector3(o.center); })
      .def_property_readonly("keypoints",
                             [](const pvn3d::ObjectPose& o) { return points(o.keypoints); })
      .def_readonly("score", &pvn3d::ObjectPose::score)
      .def_readonly("inliers", &pvn3d::ObjectPose::inliers)
      .def_readonly("points", &pvn3d::ObjectPose::points)
      .def_readonly("fit_rmse", &pvn3d::ObjectPose::fit_rmse)
      .def_readonly("confidence", &pvn3d::ObjectPose::confidence)
      .def("__repr__", [](const pvn3d::ObjectPose& o) {
        return "<pvn3d.ObjectPose " + o.class_name + " #" + std::to_string(o.instance) + ">";
      });

  py::class_<pvn3d::FrameResult>(m, "FrameResult")
      .def_readonly("usable", &pvn3d::FrameResult::usable)
      .def_readonly("reason", &pvn3d::FrameResult::reason)
      .def_readonly("valid_points", &pvn3d::FrameResult::valid_points)
      .def_readonly("objects", &pvn3d::FrameResult::objects)
      .def_readonly("low_confidence", &pvn3d::FrameResult::low_confidence)
      .def_property_readonly("total_ms",
                             [](const pvn3d::FrameResult& r) { return r.times.total_ms; })
      .def_property_readonly("device_ms",
                             [](const pvn3d::FrameResult& r) { return r.times.device_ms; });

  py::class_<pvn3d::PoseEstimator>(m, "Estimator")
      .def(py::init([](const std::string& path, const std::string& device, bool multi_instance,
                       int num_points, int frames_in_flight, uint64_t device_timeout_ms,
                       bool validation, double min_confidence, int min_instance_votes) {
             pvn3d::EstimatorOptions o;
             o.device = device;
             o.multi_instance = multi_instance;
             o.num_points = num_points;
             o.frames_in_flight = frames_in_flight;
             o.device_timeout_ms = device_timeout_ms;
             o.validation = validation;
             o.min_confidence = min_confidence;
             o.min_instance_votes = min_instance_votes;
             py::gil_scoped_release unlocked;
             return pvn3d::PoseEstimator(path, o);
           }),
           py::arg("path"), py::arg("device") = "", py::arg("multi_instance") = false,
           py::arg("num_points") = 0, py::arg("frames_in_flight") = 2,
           py::arg("device_timeout_ms") = pvn3d::EstimatorOptions{}.device_timeout_ms,
           py::arg("validation") = false, py::arg("min_confidence") = pvn3d::kDefaultMinConfidence,
           py::arg("min_instance_votes") = 0)
      .def(
          "estimate",
          [](pvn3d::PoseEstimator& est, py::array rgb, py::array depth, py::object k,
             float depth_scale) {
            const HostFrame f = host_frame(rgb, depth, k, depth_scale);
            py::gil_scoped_release unlocked;
            return est.estimate(f.frame);
          },
          py::arg("rgb"), py::arg("depth"), py::arg("K"), py::arg("depth_scale"),
          "Poses in one frame: rgb uint8 HxWx3 (RGB) or HxWx4 (RGBA); depth uint16 or float32 HxW "
          "in units of 1/depth_scale metres; K a 3x3 matrix or (fx, fy, cx, cy)")
      .def(
          "submit",
          [](pvn3d::PoseEstimator& est, py::array rgb, py::array depth, py::object k,
             float depth_scale) {
            const HostFrame f = host_frame(rgb, depth, k, depth_scale);
            py::gil_scoped_release unlocked;
            return est.submit(f.frame).id;  // the arrays may change once this returns
          },
          py::arg("rgb"), py::arg("depth"), py::arg("K"), py::arg("depth_scale"),
          "Starts a frame and returns its ticket (an int) once its memory is copied")
      .def(
          "poll", [](pvn3d::PoseEstimator& est, uint64_t t) { return est.poll({t}); },
          py::arg("ticket"))
      .def(
          "wait",
          [](pvn3d::PoseEstimator& est, uint64_t t) {
            py::gil_scoped_release unlocked;
            return est.wait({t});
          },
          py::arg("ticket"))
      .def_property_readonly("device_name", &pvn3d::PoseEstimator::device_name)
      .def_property_readonly("classes",
                             [](const pvn3d::PoseEstimator& e) { return e.model().classes; })
      .def_property_readonly("width", [](const pvn3d::PoseEstimator& e) { return e.model().width; })
      .def_property_readonly("height",
                             [](const pvn3d::PoseEstimator& e) { return e.model().height; })
      .def_property_readonly("config",
                             [](const pvn3d::PoseEstimator& e) { return e.model().config; });
}
