// The C API (include/pvn3d/pvn3d.h) over PoseEstimator: every entry point catches what the C++
// API throws and turns it into a status and this thread's last-error message.
#include "pvn3d/pvn3d.h"

#include <memory>
#include <stdexcept>
#include <string>

#include "host/capi/c_api_support.h"

namespace {

using pvn3d::capi::guarded;
using pvn3d::capi::require;

pvn3d::Frame to_frame(const pvn3d_frame& f) {
  if (f.color_format < PVN3D_COLOR_RGB8 || f.color_format > PVN3D_COLOR_BGRA8)
    throw std::invalid_argument("pvn3d_frame: unknown color_format " +
                                std::to_string(static_cast<int>(f.color_format)));
  if (f.color == nullptr) throw std::invalid_argument("pvn3d_frame: color is NULL");
  if ((f.depth_u16 == nullptr) == (f.depth_f32 == nullptr))
    throw std::invalid_argument("pvn3d_frame: set exactly one of depth_u16 and depth_f32");
  pvn3d::Frame out;
  out.color = {f.width,
               f.height,
               {f.color, f.color_bytes},
               static_cast<pvn3d::ColorFormat>(f.color_format),
               f.color_stride};
  if (f.depth_u16)
    out.depth = {
        f.width, f.height, {f.depth_u16, f.depth_bytes / sizeof(uint16_t)}, f.depth_stride};
  else
    out.depth = pvn3d::DepthImage::from_floats(
        f.width, f.height, {f.depth_f32, f.depth_bytes / sizeof(float)}, f.depth_stride);
  out.camera = {f.fx, f.fy, f.cx, f.cy};
  out.depth_scale = f.depth_scale;
  return out;
}

}  // namespace

extern "C" {

const char* pvn3d_last_error(void) {
  return pvn3d::capi::last_error.c_str();
}

const char* pvn3d_status_name(pvn3d_status status) {
  switch (status) {
    case PVN3D_OK:
      return "PVN3D_OK";
    case PVN3D_ERROR_INVALID_ARGUMENT:
      return "PVN3D_ERROR_INVALID_ARGUMENT";
    case PVN3D_ERROR_FILE:
      return "PVN3D_ERROR_FILE";
    case PVN3D_ERROR_MODEL:
      return "PVN3D_ERROR_MODEL";
    case PVN3D_ERROR_VULKAN:
      return "PVN3D_ERROR_VULKAN";
    case PVN3D_ERROR_GRAPH:
      return "PVN3D_ERROR_GRAPH";
    case PVN3D_ERROR_STATE:
      return "PVN3D_ERROR_STATE";
    case PVN3D_ERROR_OUT_OF_MEMORY:
      return "PVN3D_ERROR_OUT_OF_MEMORY";
    case PVN3D_ERROR_INTERNAL:
      return "PVN3D_ERROR_INTERNAL";
  }
  return "unknown status";
}

const char* pvn3d_version(void) {
  return pvn3d::version();
}

void pvn3d_options_init(pvn3d_options* o) {
  if (o == nullptr) return;
  const pvn3d::EstimatorOptions d;
  *o = pvn3d_options{};
  o->num_points = d.num_points;
  o->multi_instance = d.multi_instance;
  o->frames_in_flight = d.frames_in_flight;
  o->max_frame_pixels = d.max_frame_pixels;
  o->device_timeout_ms = d.device_timeout_ms;
  o->validation = d.validation;
  o->min_confidence = d.min_confidence;
  o->min_instance_votes = d.min_instance_votes;
  o->max_instances_per_class = d.max_instances_per_class;
  o->precision = PVN3D_PRECISION_AUTO;
}

pvn3d_status pvn3d_estimator_create(const char* model_path, const pvn3d_options* options,
                                    pvn3d_estimator** out) {
  return guarded([&] {
    require(model_path, "pvn3d_estimator_create", "model_path");
    require(out, "pvn3d_estimator_create", "out");
    pvn3d::EstimatorOptions o;
    if (options) {
      if (options->device) o.device = options->device;
      o.num_points = options->num_points;
      o.multi_instance = options->multi_instance != 0;
      o.frames_in_flight = options->frames_in_flight;
      o.max_frame_pixels = options->max_frame_pixels;
      o.device_timeout_ms = options->device_timeout_ms;
      o.validation = options->validation != 0;
      o.min_confidence = options->min_confidence;
      o.min_instance_votes = options->min_instance_votes;
      o.max_instances_per_class = options->max_instances_per_class;
      switch (options->precision) {
        case PVN3D_PRECISION_AUTO:
          o.precision = pvn3d::Precision::kAuto;
          break;
        case PVN3D_PRECISION_FP32:
          o.precision = pvn3d::Precision::kFp32;
          break;
        case PVN3D_PRECISION_FP16:
          o.precision = pvn3d::Precision::kFp16;
          break;
        default:
          throw std::invalid_argument(
              "pvn3d_estimator_create: options->precision = " + std::to_string(options->precision) +
              " is not a pvn3d_precision (0 auto, 1 fp32, 2 fp16)");
      }
    }
    *out = new pvn3d_estimator{pvn3d::PoseEstimator(model_path, o)};
  });
}

void pvn3d_estimator_destroy(pvn3d_estimator* estimator) {
  delete estimator;
}

pvn3d_status pvn3d_estimator_model_size(const pvn3d_estimator* e, int* width, int* height) {
  return guarded([&] {
    require(e, "pvn3d_estimator_model_size", "estimator");
    require(width, "pvn3d_estimator_model_size", "width");
    require(height, "pvn3d_estimator_model_size", "height");
    *width = e->estimator.model().width;
    *height = e->estimator.model().height;
  });
}

size_t pvn3d_estimator_class_count(const pvn3d_estimator* e) {
  return e ? e->estimator.model().classes.size() : 0;
}

pvn3d_status pvn3d_estimator_class_name(const pvn3d_estimator* e, size_t index, const char** name) {
  return guarded([&] {
    require(e, "pvn3d_estimator_class_name", "estimator");
    require(name, "pvn3d_estimator_class_name", "name");
    const auto& classes = e->estimator.model().classes;
    if (index >= classes.size())
      throw std::invalid_argument("pvn3d_estimator_class_name: index " + std::to_string(index) +
                                  " is not below the model's " + std::to_string(classes.size()) +
                                  " classes");
    *name = classes[index].c_str();
  });
}

void pvn3d_frame_init(pvn3d_frame* frame) {
  if (frame) *frame = pvn3d_frame{};
}

pvn3d_status pvn3d_estimate(pvn3d_estimator* e, const pvn3d_frame* frame, pvn3d_result** out) {
  return guarded([&] {
    require(e, "pvn3d_estimate", "estimator");
    require(frame, "pvn3d_estimate", "frame");
    require(out, "pvn3d_estimate", "out");
    auto r = std::make_unique<pvn3d_result>(pvn3d_result{e->estimator.estimate(to_frame(*frame))});
    *out = r.release();
  });
}

pvn3d_status pvn3d_submit(pvn3d_estimator* e, const pvn3d_frame* frame, uint64_t* ticket) {
  return guarded([&] {
    require(e, "pvn3d_submit", "estimator");
    require(frame, "pvn3d_submit", "frame");
    require(ticket, "pvn3d_submit", "ticket");
    *ticket = e->estimator.submit(to_frame(*frame)).id;
  });
}

pvn3d_status pvn3d_poll(pvn3d_estimator* e, uint64_t ticket, int* done) {
  return guarded([&] {
    require(e, "pvn3d_poll", "estimator");
    require(done, "pvn3d_poll", "done");
    *done = e->estimator.poll(pvn3d::Ticket{ticket}) ? 1 : 0;
  });
}

pvn3d_status pvn3d_wait(pvn3d_estimator* e, uint64_t ticket, pvn3d_result** out) {
  return guarded([&] {
    require(e, "pvn3d_wait", "estimator");
    require(out, "pvn3d_wait", "out");
    auto r = std::make_unique<pvn3d_result>(pvn3d_result{e->estimator.wait(pvn3d::Ticket{ticket})});
    *out = r.release();
  });
}

void pvn3d_result_destroy(pvn3d_result* result) {
  delete result;
}

int pvn3d_result_usable(const pvn3d_result* r) {
  return r && r->result.usable ? 1 : 0;
}

const char* pvn3d_result_reason(const pvn3d_result* r) {
  return r ? r->result.reason.c_str() : "";
}

int pvn3d_result_valid_points(const pvn3d_result* r) {
  return r ? r->result.valid_points : 0;
}

int pvn3d_result_low_confidence(const pvn3d_result* r) {
  return r ? r->result.low_confidence : 0;
}

double pvn3d_result_total_ms(const pvn3d_result* r) {
  return r ? r->result.times.total_ms : 0.0;
}

size_t pvn3d_result_object_count(const pvn3d_result* r) {
  return r ? r->result.objects.size() : 0;
}

pvn3d_status pvn3d_result_object(const pvn3d_result* r, size_t index, pvn3d_object_pose* out) {
  return guarded([&] {
    require(r, "pvn3d_result_object", "result");
    require(out, "pvn3d_result_object", "out");
    pvn3d::capi::require_index(index, r->result.objects.size(), "pvn3d_result_object");
    const pvn3d::ObjectPose& o = r->result.objects[index];
    pvn3d_object_pose p{};
    p.class_id = o.class_id;
    p.class_name = o.class_name.c_str();
    p.instance = o.instance;
    pvn3d::capi::copy_pose(o.rotation, o.translation, p.rotation, p.translation);
    p.score = o.score;
    p.inliers = o.inliers;
    p.points = o.points;
    p.fit_rmse = o.fit_rmse;
    p.confidence = o.confidence;
    *out = p;
  });
}

}  // extern "C"
