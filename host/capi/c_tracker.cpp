// The C API's tracker (include/pvn3d/pvn3d.h) over pvn3d::Tracker, on its estimator's device.
#include <memory>
#include <stdexcept>
#include <string>

#include "host/capi/c_api_support.h"
#include "pvn3d/tracker.h"

struct pvn3d_tracker {
  pvn3d::Tracker tracker;
};

struct pvn3d_track_result {
  pvn3d::TrackResult result;
};

namespace {

using pvn3d::capi::guarded;
using pvn3d::capi::require;

pvn3d::TrackerOptions tracker_options(const pvn3d_tracker_options& o) {
  pvn3d::TrackerOptions t;
  t.max_objects = o.max_objects;
  t.iterations = o.iterations;
  t.initial_gate = o.initial_gate;
  t.gate = o.gate;
  t.min_confidence = o.min_confidence;
  t.min_view_fraction = o.min_view_fraction;
  t.redetect_every = o.redetect_every;
  return t;
}

// The C arrays into TrackerOptions' per-class vectors; the tracker checks the values.
void copy_model_points(size_t classes, const float* const* points, const size_t* counts,
                       const float* const* normals, pvn3d::TrackerOptions& t) {
  require(points, "pvn3d_tracker_create", "model_points");
  require(counts, "pvn3d_tracker_create", "point_counts");
  t.model_points.assign(classes, {});
  if (normals) t.model_normals.assign(classes, {});
  for (size_t c = 1; c < classes; ++c) {
    if (counts[c] == 0) continue;
    if (points[c] == nullptr)
      throw std::invalid_argument("pvn3d_tracker_create: model_points[" + std::to_string(c) +
                                  "] is NULL but point_counts[" + std::to_string(c) + "] is " +
                                  std::to_string(counts[c]));
    for (size_t i = 0; i < counts[c]; ++i)
      t.model_points[c].push_back({points[c][3 * i], points[c][3 * i + 1], points[c][3 * i + 2]});
    if (normals && normals[c])
      for (size_t i = 0; i < counts[c]; ++i)
        t.model_normals[c].push_back(
            {normals[c][3 * i], normals[c][3 * i + 1], normals[c][3 * i + 2]});
  }
}

}  // namespace

extern "C" {

void pvn3d_tracker_options_init(pvn3d_tracker_options* o) {
  if (o == nullptr) return;
  const pvn3d::TrackerOptions d;
  *o = pvn3d_tracker_options{d.max_objects,    d.iterations,        d.initial_gate,  d.gate,
                             d.min_confidence, d.min_view_fraction, d.redetect_every};
}

pvn3d_status pvn3d_tracker_create(const pvn3d_estimator* e, const pvn3d_tracker_options* options,
                                  const float* const* model_points, const size_t* point_counts,
                                  const float* const* model_normals, pvn3d_tracker** out) {
  return guarded([&] {
    require(e, "pvn3d_tracker_create", "estimator");
    require(out, "pvn3d_tracker_create", "out");
    pvn3d_tracker_options o;
    pvn3d_tracker_options_init(&o);
    if (options) o = *options;
    pvn3d::TrackerOptions t = tracker_options(o);
    const pvn3d::ModelSummary& model = e->estimator.model();
    copy_model_points(model.classes.size(), model_points, point_counts, model_normals, t);
    *out = new pvn3d_tracker{pvn3d::Tracker(model, t, e->estimator.device())};
  });
}

void pvn3d_tracker_destroy(pvn3d_tracker* tracker) {
  delete tracker;
}

pvn3d_status pvn3d_tracker_seed(pvn3d_tracker* t, const pvn3d_result* detection, int keep_better) {
  return guarded([&] {
    require(t, "pvn3d_tracker_seed", "tracker");
    require(detection, "pvn3d_tracker_seed", "detection");
    t->tracker.seed(detection->result,
                    keep_better ? pvn3d::SeedMode::kKeepBetter : pvn3d::SeedMode::kReplace);
  });
}

pvn3d_status pvn3d_tracker_track(pvn3d_tracker* t, const pvn3d_frame* f, pvn3d_track_result** out) {
  return guarded([&] {
    require(t, "pvn3d_tracker_track", "tracker");
    require(f, "pvn3d_tracker_track", "frame");
    require(out, "pvn3d_tracker_track", "out");
    if (f->depth_u16 == nullptr)
      throw std::invalid_argument("pvn3d_tracker_track: the tracker takes depth_u16 frames");
    if (f->width <= 0 || f->height <= 0)
      throw std::invalid_argument("pvn3d_tracker_track: the frame is " + std::to_string(f->width) +
                                  " x " + std::to_string(f->height));
    const size_t pixels = static_cast<size_t>(f->width) * static_cast<size_t>(f->height);
    if (f->depth_stride != 0 && f->depth_stride != static_cast<size_t>(f->width) * 2)
      throw std::invalid_argument("pvn3d_tracker_track: depth_stride " +
                                  std::to_string(f->depth_stride) +
                                  ": the tracker takes packed rows (0 or width x 2)");
    if (f->depth_bytes < pixels * sizeof(uint16_t))
      throw std::invalid_argument(
          "pvn3d_tracker_track: depth_bytes " + std::to_string(f->depth_bytes) + " is less than " +
          std::to_string(f->width) + " x " + std::to_string(f->height) + " x 2");
    const pvn3d::DepthImage depth{f->width, f->height, {f->depth_u16, pixels}};
    auto r = std::make_unique<pvn3d_track_result>(
        pvn3d_track_result{t->tracker.track(depth, {f->fx, f->fy, f->cx, f->cy}, f->depth_scale)});
    *out = r.release();
  });
}

int pvn3d_tracker_needs_detection(const pvn3d_tracker* t) {
  return t ? t->tracker.needs_detection() : 1;
}

void pvn3d_track_result_destroy(pvn3d_track_result* result) {
  delete result;
}

size_t pvn3d_track_result_object_count(const pvn3d_track_result* r) {
  return r ? r->result.objects.size() : 0;
}

pvn3d_status pvn3d_track_result_object(const pvn3d_track_result* r, size_t index,
                                       pvn3d_tracked_object* out) {
  return guarded([&] {
    require(r, "pvn3d_track_result_object", "result");
    require(out, "pvn3d_track_result_object", "out");
    pvn3d::capi::require_index(index, r->result.objects.size(), "pvn3d_track_result_object");
    const pvn3d::TrackedObject& o = r->result.objects[index];
    pvn3d_tracked_object p{};
    p.class_id = o.class_id;
    p.class_name = o.class_name.c_str();
    p.instance = o.instance;
    pvn3d::capi::copy_pose(o.rotation, o.translation, p.rotation, p.translation);
    p.lost = o.lost;
    p.loss = pvn3d::track_loss_name(o.loss);
    p.confidence = o.confidence;
    p.frames_tracked = o.frames_tracked;
    *out = p;
  });
}

int pvn3d_track_result_needs_detection(const pvn3d_track_result* r) {
  return r ? r->result.needs_detection : 0;
}

const char* pvn3d_track_result_detection_reason(const pvn3d_track_result* r) {
  return r ? r->result.detection_reason.c_str() : "";
}

}  // extern "C"
