/* pvn3d's C API (C11): the C++ PoseEstimator (pvn3d/pose_estimator.h) behind opaque handles, for
 * apps in C and for other languages' foreign-function interfaces.
 *
 *   pvn3d_estimator* est = NULL;
 *   if (pvn3d_estimator_create("model.pvn3d", NULL, &est) != PVN3D_OK)
 *     fprintf(stderr, "%s\n", pvn3d_last_error());
 *   pvn3d_frame f;
 *   pvn3d_frame_init(&f);
 *   f.width = 640; f.height = 480; f.color = rgb; f.color_bytes = 640 * 480 * 3;
 *   f.depth_u16 = depth; f.depth_bytes = 640 * 480 * 2;
 *   f.fx = 572.4f; f.fy = 573.6f; f.cx = 325.3f; f.cy = 242.0f; f.depth_scale = 1000;
 *   pvn3d_result* r = NULL;
 *   if (pvn3d_estimate(est, &f, &r) == PVN3D_OK) {
 *     for (size_t i = 0; i < pvn3d_result_object_count(r); ++i) {
 *       pvn3d_object_pose o;
 *       pvn3d_result_object(r, i, &o);   // o.class_name, o.rotation, o.translation, ...
 *     }
 *     pvn3d_result_destroy(r);
 *   }
 *   pvn3d_estimator_destroy(est);
 *
 * Every function that can fail returns a pvn3d_status; PVN3D_OK is 0. On failure
 * pvn3d_last_error() gives the message (the same text the C++ API's exception carries), kept per
 * thread until that thread's next failing call. No exception crosses this boundary. Outputs are
 * written only on success. Handles are not thread-safe: one estimator per thread (estimators
 * run concurrently). The rules for frames, tickets and errors are those of pvn3d/pose_estimator.h.
 */
#ifndef PVN3D_PVN3D_H
#define PVN3D_PVN3D_H

#include <stddef.h>
#include <stdint.h>

#include "pvn3d/api.h"
#include "pvn3d/version.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum pvn3d_status {
  PVN3D_OK = 0,
  PVN3D_ERROR_INVALID_ARGUMENT = 1, /* a NULL pointer, a bad frame, option or ticket */
  PVN3D_ERROR_FILE = 2,             /* a file missing, unreadable or malformed */
  PVN3D_ERROR_MODEL = 3,            /* the model file is missing or malformed */
  PVN3D_ERROR_VULKAN = 4,           /* no usable device, out of memory, device lost, timeout */
  PVN3D_ERROR_GRAPH = 5,            /* the model cannot run on this device (limits) */
  PVN3D_ERROR_STATE = 6,            /* the estimator failed earlier (see pvn3d_last_error) */
  PVN3D_ERROR_OUT_OF_MEMORY = 7,    /* host memory */
  PVN3D_ERROR_INTERNAL = 8          /* anything else: a bug, please report it */
} pvn3d_status;

/* The message of this thread's last failed call ("" before any). Valid until the thread's next
 * failing call. */
PVN3D_API const char* pvn3d_last_error(void);
/* "PVN3D_OK", "PVN3D_ERROR_MODEL", ...; "unknown status" for other values. */
PVN3D_API const char* pvn3d_status_name(pvn3d_status status);
/* The library's version, "MAJOR.MINOR.PATCH". */
PVN3D_API const char* pvn3d_version(void);

typedef struct pvn3d_estimator pvn3d_estimator;
typedef struct pvn3d_result pvn3d_result;

/* How the network stores features (EstimatorOptions::precision); arithmetic is fp32 in both. */
typedef enum pvn3d_precision {
  PVN3D_PRECISION_AUTO = 0, /* fp32 on CPU devices, fp16 on GPUs with 16-bit storage buffers */
  PVN3D_PRECISION_FP32 = 1,
  PVN3D_PRECISION_FP16 = 2 /* needs storageBuffer16BitAccess */
} pvn3d_precision;

/* A subset of EstimatorOptions; pvn3d_options_init() gives the C++ defaults. */
typedef struct pvn3d_options {
  const char* device;          /* index or name substring; NULL or "": automatic */
  int num_points;              /* 0: the model's own */
  int multi_instance;          /* non-zero: several instances per class */
  int frames_in_flight;        /* 1 to 4 (2) */
  int64_t max_frame_pixels;    /* the largest frame accepted (1920 x 1440) */
  uint64_t device_timeout_ms;  /* a frame taking longer fails the estimator (600000) */
  int validation;              /* non-zero: the Khronos validation layer */
  double min_confidence;       /* poses below this confidence are not reported; 0 keeps all */
  int min_instance_votes;      /* multi-instance: votes a cluster needs; 0 scales with the points */
  int max_instances_per_class; /* multi-instance: at most this many per class (4) */
  int precision;               /* a pvn3d_precision (PVN3D_PRECISION_AUTO) */
} pvn3d_options;

PVN3D_API void pvn3d_options_init(pvn3d_options* options);

/* options may be NULL (the defaults). On success *out is a new estimator. */
PVN3D_API pvn3d_status pvn3d_estimator_create(const char* model_path, const pvn3d_options* options,
                                              pvn3d_estimator** out);
/* NULL is ignored. Waits for frames still in flight. */
PVN3D_API void pvn3d_estimator_destroy(pvn3d_estimator* estimator);

/* The model's input size and classes (index 0 is the background). *name stays valid while the
 * estimator lives. */
PVN3D_API pvn3d_status pvn3d_estimator_model_size(const pvn3d_estimator* estimator, int* width,
                                                  int* height);
PVN3D_API size_t pvn3d_estimator_class_count(const pvn3d_estimator* estimator);
PVN3D_API pvn3d_status pvn3d_estimator_class_name(const pvn3d_estimator* estimator, size_t index,
                                                  const char** name);

typedef enum pvn3d_color_format {
  PVN3D_COLOR_RGB8 = 0,
  PVN3D_COLOR_BGR8 = 1,
  PVN3D_COLOR_RGBA8 = 2,
  PVN3D_COLOR_BGRA8 = 3
} pvn3d_color_format;

/* One RGB-D frame in host memory, as ColorImage / DepthImage / Frame describe it. Exactly one of
 * depth_u16 and depth_f32 is set; *_bytes are the sizes of the memory given, *_stride the bytes
 * from one row to the next (0: packed rows). */
typedef struct pvn3d_frame {
  int width, height;
  const uint8_t* color;
  size_t color_bytes;
  pvn3d_color_format color_format;
  size_t color_stride;
  const uint16_t* depth_u16;
  const float* depth_f32;
  size_t depth_bytes;
  size_t depth_stride;
  float fx, fy, cx, cy; /* pinhole intrinsics at this frame's size, pixels */
  float depth_scale;    /* depth units per metre */
} pvn3d_frame;

PVN3D_API void pvn3d_frame_init(pvn3d_frame* frame);

/* submit + wait. On success *out is a new result (pvn3d_result_destroy). */
PVN3D_API pvn3d_status pvn3d_estimate(pvn3d_estimator* estimator, const pvn3d_frame* frame,
                                      pvn3d_result** out);
/* Frames in flight: the frame's memory may be reused once pvn3d_submit returns. */
PVN3D_API pvn3d_status pvn3d_submit(pvn3d_estimator* estimator, const pvn3d_frame* frame,
                                    uint64_t* ticket);
/* *done = 1 once the device has finished the frame, else 0. */
PVN3D_API pvn3d_status pvn3d_poll(pvn3d_estimator* estimator, uint64_t ticket, int* done);
PVN3D_API pvn3d_status pvn3d_wait(pvn3d_estimator* estimator, uint64_t ticket, pvn3d_result** out);

/* One object's pose (ObjectPose). class_name stays valid while the result lives. */
typedef struct pvn3d_object_pose {
  int class_id; /* 1.. */
  const char* class_name;
  int instance;
  double rotation[9];    /* object -> camera, row-major */
  double translation[3]; /* metres, camera frame */
  double score;          /* inliers / points, 0 to 1 */
  int inliers, points;
  double fit_rmse;   /* metres */
  double confidence; /* how likely the pose is right (ADD-S < 2 cm), 0 to 1 */
} pvn3d_object_pose;

/* NULL is ignored. */
PVN3D_API void pvn3d_result_destroy(pvn3d_result* result);
/* Non-zero when the frame had enough valid depth pixels to estimate anything. */
PVN3D_API int pvn3d_result_usable(const pvn3d_result* result);
/* Why not, when not usable ("" otherwise); valid while the result lives. */
PVN3D_API const char* pvn3d_result_reason(const pvn3d_result* result);
PVN3D_API int pvn3d_result_valid_points(const pvn3d_result* result);
/* Poses found but not reported: their confidence was below pvn3d_options::min_confidence. */
PVN3D_API int pvn3d_result_low_confidence(const pvn3d_result* result);
PVN3D_API double pvn3d_result_total_ms(const pvn3d_result* result);
PVN3D_API size_t pvn3d_result_object_count(const pvn3d_result* result);
/* PVN3D_ERROR_INVALID_ARGUMENT for an index >= pvn3d_result_object_count(). */
PVN3D_API pvn3d_status pvn3d_result_object(const pvn3d_result* result, size_t index,
                                           pvn3d_object_pose* out);

/* The tracker (pvn3d/tracker.h): a pose for every frame between detections.
 *
 *   pvn3d_tracker* tr = NULL;
 *   pvn3d_tracker_create(est, NULL, points, counts, NULL, &tr);   // points[c]: xyz per class c
 *   for (each frame) {
 *     if (pvn3d_tracker_needs_detection(tr)) { pvn3d_estimate(est, &f, &r);
 *                                              pvn3d_tracker_seed(tr, r, 0); }
 *     pvn3d_tracker_track(tr, &f, &t);   // f's depth only: depth_u16, packed, the model's size
 *     ... pvn3d_track_result_object(t, i, &o) ...
 *   }
 */
typedef struct pvn3d_tracker pvn3d_tracker;
typedef struct pvn3d_track_result pvn3d_track_result;

/* A subset of TrackerOptions; pvn3d_tracker_options_init() gives the C++ defaults. */
typedef struct pvn3d_tracker_options {
  int max_objects;         /* objects tracked at once (8) */
  int iterations;          /* ICP iterations per frame (6) */
  float initial_gate;      /* metres, the first iteration's (0.04) */
  float gate;              /* metres, the last iterations' and the confidence's (0.015) */
  float min_confidence;    /* below this an object is lost (0.3) */
  float min_view_fraction; /* less of it in view and it is lost (0.5) */
  int redetect_every;      /* ask for a detection every this many frames (0: when needed) */
} pvn3d_tracker_options;

PVN3D_API void pvn3d_tracker_options_init(pvn3d_tracker_options* options);

/* On the estimator's device, for its classes and input size. For each class c = 1 ..
 * class_count - 1: model_points[c] holds point_counts[c] points (x y z, metres, object frame),
 * model_normals[c] as many unit normals or NULL; model_points[0] and classes with no points are
 * ignored (NULL, 0). model_normals may be NULL. options may be NULL (the defaults). */
PVN3D_API pvn3d_status pvn3d_tracker_create(const pvn3d_estimator* estimator,
                                            const pvn3d_tracker_options* options,
                                            const float* const* model_points,
                                            const size_t* point_counts,
                                            const float* const* model_normals, pvn3d_tracker** out);
/* NULL is ignored. */
PVN3D_API void pvn3d_tracker_destroy(pvn3d_tracker* tracker);
/* keep_better = 0: the detection replaces what is tracked; non-zero: each detected pose
 * challenges the tracked one of its class and the better supported is kept (SeedMode). */
PVN3D_API pvn3d_status pvn3d_tracker_seed(pvn3d_tracker* tracker, const pvn3d_result* detection,
                                          int keep_better);
/* Of the frame only its depth is read: depth_u16, packed rows (depth_stride 0 or width x 2), at
 * the tracker's size; fx .. cy and depth_scale as for pvn3d_estimate. */
PVN3D_API pvn3d_status pvn3d_tracker_track(pvn3d_tracker* tracker, const pvn3d_frame* frame,
                                           pvn3d_track_result** out);
/* Non-zero before the first seed, after a loss, with nothing tracked, or every redetect_every
 * frames. */
PVN3D_API int pvn3d_tracker_needs_detection(const pvn3d_tracker* tracker);

/* One tracked object (TrackedObject). class_name and loss stay valid while the result lives. */
typedef struct pvn3d_tracked_object {
  int class_id;
  const char* class_name;
  int instance;
  double rotation[9];    /* object -> camera, row-major; when lost, the last pose tracked */
  double translation[3]; /* metres */
  int lost;              /* non-zero: lost in this frame (the pose is not fresh) */
  const char* loss;      /* "none", "low confidence", "left the view", "no depth", ... */
  double confidence;     /* the share of its model points in view that lie on the depth */
  int frames_tracked;    /* since its detection, this frame included */
} pvn3d_tracked_object;

/* NULL is ignored. */
PVN3D_API void pvn3d_track_result_destroy(pvn3d_track_result* result);
PVN3D_API size_t pvn3d_track_result_object_count(const pvn3d_track_result* result);
/* PVN3D_ERROR_INVALID_ARGUMENT for an index >= pvn3d_track_result_object_count(). */
PVN3D_API pvn3d_status pvn3d_track_result_object(const pvn3d_track_result* result, size_t index,
                                                 pvn3d_tracked_object* out);
/* Whether this frame asks for a detection, and why ("" when not). */
PVN3D_API int pvn3d_track_result_needs_detection(const pvn3d_track_result* result);
PVN3D_API const char* pvn3d_track_result_detection_reason(const pvn3d_track_result* result);

#ifdef __cplusplus
}
#endif

#endif /* PVN3D_PVN3D_H */
