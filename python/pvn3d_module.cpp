// The Python module `pvn3d` (pybind11): PoseEstimator as pvn3d.Estimator, numpy arrays in and
// out, pvn3d's errors as Python exceptions with the same messages (python/README.md).
//
//   est = pvn3d.Estimator("model.pvn3d", device="", multi_instance=False, min_confidence=0.2,
//                         precision="auto")   # or "fp32", "fp16"; est.precision says which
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

#include "host_arrays.h"
#include "pvn3d/pose_estimator.h"

namespace py = pybind11;

using namespace pvn3d::python;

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
                       bool validation, double min_confidence, int min_instance_votes,
                       const std::string& precision) {
             pvn3d::EstimatorOptions o;
             if (precision == "fp32") {
               o.precision = pvn3d::Precision::kFp32;
             } else if (precision == "fp16") {
               o.precision = pvn3d::Precision::kFp16;
             } else if (precision != "auto") {
               throw py::value_error("precision must be 'auto', 'fp32' or 'fp16', got '" +
                                     precision + "'");
             }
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
           py::arg("min_instance_votes") = 0, py::arg("precision") = "auto")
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
      .def_property_readonly("precision",
                             [](const pvn3d::PoseEstimator& est) {
                               return est.precision() == pvn3d::Precision::kFp16 ? "fp16" : "fp32";
                             })
      .def_property_readonly("classes",
                             [](const pvn3d::PoseEstimator& e) { return e.model().classes; })
      .def_property_readonly("width", [](const pvn3d::PoseEstimator& e) { return e.model().width; })
      .def_property_readonly("height",
                             [](const pvn3d::PoseEstimator& e) { return e.model().height; })
      .def_property_readonly("config",
                             [](const pvn3d::PoseEstimator& e) { return e.model().config; });

  bind_tracker(m);
}
