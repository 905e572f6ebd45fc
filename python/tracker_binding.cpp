// pvn3d.Tracker (include/pvn3d/tracker.h) for Python, on an estimator's device:
//
//   tr = pvn3d.Tracker(est, model_points)      # model_points[c]: Nx3 metres, object frame
//   if tr.needs_detection: tr.seed(est.estimate(rgb, depth, K, scale))
//   t = tr.track(depth, K, scale)               # uint16 HxW at the estimator's size
//   for o in t.objects: o.class_name, o.rotation, o.translation, o.lost, o.confidence
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "host_arrays.h"
#include "pvn3d/tracker.h"

namespace pvn3d::python {

namespace {

// Per class id: None or an N x 3 array (float32 or float64, any strides).
std::vector<std::vector<std::array<float, 3>>> per_class_points(py::list classes,
                                                                const char* what) {
  std::vector<std::vector<std::array<float, 3>>> out;
  for (size_t c = 0; c < classes.size(); ++c) {
    out.emplace_back();
    if (classes[c].is_none()) continue;
    const auto a = py::array_t<double, py::array::forcecast>::ensure(classes[c]);
    if (!a || a.ndim() != 2 || a.shape(1) != 3)
      throw std::invalid_argument(std::string(what) + "[" + std::to_string(c) +
                                  "] must be None or an N x 3 array");
    const auto v = a.unchecked<2>();
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      out.back().push_back(
          {static_cast<float>(v(i, 0)), static_cast<float>(v(i, 1)), static_cast<float>(v(i, 2))});
  }
  return out;
}

}  // namespace

void bind_tracker(py::module_& m) {
  py::enum_<SeedMode>(m, "SeedMode")
      .value("REPLACE", SeedMode::kReplace)
      .value("KEEP_BETTER", SeedMode::kKeepBetter);

  py::class_<TrackedObject>(m, "TrackedObject")
      .def_readonly("class_id", &TrackedObject::class_id)
      .def_readonly("class_name", &TrackedObject::class_name)
      .def_readonly("instance", &TrackedObject::instance)
      .def_property_readonly("rotation", [](const TrackedObject& o) { return matrix(o.rotation); })
      .def_property_readonly("translation",
                             [](const TrackedObject& o) { return vector3(o.translation); })
      .def_readonly("lost", &TrackedObject::lost)
      .def_property_readonly("loss", [](const TrackedObject& o) { return track_loss_name(o.loss); })
      .def_readonly("confidence", &TrackedObject::confidence)
      .def_readonly("view_fraction", &TrackedObject::view_fraction)
      .def_readonly("rms_residual", &TrackedObject::rms_residual)
      .def_readonly("frames_tracked", &TrackedObject::frames_tracked)
      .def("__repr__", [](const TrackedObject& o) {
        return "<pvn3d.TrackedObject " + o.class_name + (o.lost ? " lost>" : ">");
      });

  py::class_<TrackResult>(m, "TrackResult")
      .def_readonly("objects", &TrackResult::objects)
      .def_readonly("needs_detection", &TrackResult::needs_detection)
      .def_readonly("detection_reason", &TrackResult::detection_reason)
      .def_readonly("frames_since_detection", &TrackResult::frames_since_detection)
      .def_property_readonly("total_ms", [](const TrackResult& r) { return r.times.total_ms; });

  py::class_<Tracker>(m, "Tracker")
      .def(py::init([](const PoseEstimator& est, py::list model_points, py::object model_normals,
                       int max_objects, int iterations, float min_confidence,
                       float min_view_fraction, int redetect_every) {
             TrackerOptions o;
             o.model_points = per_class_points(model_points, "model_points");
             if (!model_normals.is_none())
               o.model_normals = per_class_points(model_normals.cast<py::list>(), "model_normals");
             o.max_objects = max_objects;
             o.iterations = iterations;
             o.min_confidence = min_confidence;
             o.min_view_fraction = min_view_fraction;
             o.redetect_every = redetect_every;
             py::gil_scoped_release unlocked;
             return Tracker(est.model(), o, est.device());
           }),
           py::arg("estimator"), py::arg("model_points"), py::arg("model_normals") = py::none(),
           py::arg("max_objects") = TrackerOptions{}.max_objects,
           py::arg("iterations") = TrackerOptions{}.iterations,
           py::arg("min_confidence") = TrackerOptions{}.min_confidence,
           py::arg("min_view_fraction") = TrackerOptions{}.min_view_fraction,
           py::arg("redetect_every") = 0,
           "A tracker on the estimator's device for its classes and input size; model_points[c] "
           "(None or N x 3, metres, object frame) per class id, index 0 ignored")
      .def(
          "seed",
          [](Tracker& t, const FrameResult& detection, bool keep_better) {
            t.seed(detection, keep_better ? SeedMode::kKeepBetter : SeedMode::kReplace);
          },
          py::arg("detection"), py::arg("keep_better") = false)
      .def(
          "track",
          [](Tracker& t, py::array depth, py::object k, float depth_scale) {
            if (!py::isinstance<py::array_t<uint16_t>>(depth))
              throw py::type_error("depth must be a numpy array of uint16, not " +
                                   py::str(depth.dtype()).cast<std::string>());
            const auto packed = py::array_t<uint16_t, py::array::c_style>(depth);
            if (packed.ndim() != 2)
              throw std::invalid_argument("depth must have 2 dimensions (height, width), not " +
                                          std::to_string(packed.ndim()));
            const DepthImage d{static_cast<int>(packed.shape(1)),
                               static_cast<int>(packed.shape(0)),
                               {packed.data(), static_cast<size_t>(packed.size())}};
            const CameraIntrinsics camera = intrinsics(k);
            py::gil_scoped_release unlocked;
            return t.track(d, camera, depth_scale);
          },
          py::arg("depth"), py::arg("K"), py::arg("depth_scale"),
          "Refines every tracked pose against this depth (uint16 HxW, the tracker's size)")
      .def_property_readonly("needs_detection", &Tracker::needs_detection)
      .def_property_readonly("tracked_objects", &Tracker::tracked_objects);
}

}  // namespace pvn3d::python
