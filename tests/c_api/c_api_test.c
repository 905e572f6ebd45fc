/* The C API (include/pvn3d/pvn3d.h), compiled as C11: the shipped model on the shipped scene,
 * every ground-truth object found within MAX_ERROR_M of its BOP ground-truth translation (the
 * scene's scene_gt.json, read here), through estimate and through submit / poll / wait; and the
 * statuses and messages of bad calls.
 *
 *   c_api_test MODEL RGB.png DEPTH.png CAMERA.json SCENE_GT.json
 *
 * Prints "c_api_test: PASSED" and exits 0 when every check holds. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pvn3d/pvn3d.h"

#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>

/* The shipped model's ADD-S stays under 4 cm on this scene (tests/runtime/shipped_model_test.cpp);
 * the translation of the object's origin gets 5 cm. */
#define MAX_ERROR_M 0.05
#define MAX_OBJECTS 16

static int failures = 0;
static double min_confidence = 0; /* pvn3d_options_init's */

#define CHECK(cond, ...)                                        \
  do {                                                          \
    if (!(cond)) {                                              \
      ++failures;                                               \
      fprintf(stderr, "c_api_test:%d: %s: ", __LINE__, #cond);  \
      fprintf(stderr, __VA_ARGS__);                             \
      fprintf(stderr, "\n");                                    \
    }                                                           \
  } while (0)

static char* read_text(const char* path) {
  FILE* f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "c_api_test: cannot open %s\n", path);
    exit(2);
  }
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char* text = malloc((size_t)n + 1);
  if (!text || fread(text, 1, (size_t)n, f) != (size_t)n) exit(2);
  text[n] = 0;
  fclose(f);
  return text;
}

/* The number after "key": in a flat JSON object. */
static double json_number(const char* text, const char* key) {
  char quoted[64];
  snprintf(quoted, sizeof quoted, "\"%s\"", key);
  const char* at = strstr(text, quoted);
  if (!at || !(at = strchr(at, ':'))) {
    fprintf(stderr, "c_api_test: no %s in the camera file\n", key);
    exit(2);
  }
  return strtod(at + 1, NULL);
}

typedef struct {
  int obj_id;
  double t[3]; /* metres */
} GroundTruth;

/* Frame 0's objects of a BOP scene_gt.json: each entry holds "cam_t_m2c": [x, y, z] (mm) and
 * "obj_id", in that order. */
static int read_ground_truth(const char* text, GroundTruth* gt, int max) {
  int n = 0;
  const char* at = text;
  while (n < max && (at = strstr(at, "\"cam_t_m2c\"")) != NULL) {
    at = strchr(at, '[') + 1;
    char* end = NULL;
    for (int i = 0; i < 3; ++i) {
      gt[n].t[i] = strtod(at, &end) / 1000.0;
      at = strchr(end, i < 2 ? ',' : ']') + 1;
    }
    at = strchr(strstr(at, "\"obj_id\""), ':') + 1;
    gt[n].obj_id = (int)strtol(at, NULL, 10);
    ++n;
  }
  return n;
}

static void check_poses(const pvn3d_result* r, const GroundTruth* gt, int n_gt, const char* how) {
  CHECK(pvn3d_result_usable(r), "%s: not usable: %s", how, pvn3d_result_reason(r));
  const size_t n = pvn3d_result_object_count(r);
  for (int g = 0; g < n_gt; ++g) {
    double best = INFINITY;
    for (size_t i = 0; i < n; ++i) {
      pvn3d_object_pose o;
      CHECK(pvn3d_result_object(r, i, &o) == PVN3D_OK, "%s", pvn3d_last_error());
      CHECK(o.confidence >= min_confidence && o.confidence <= 1,
            "%s: confidence %g is not in [%g, 1]", how, o.confidence, min_confidence);
      if (o.class_id != gt[g].obj_id) continue;
      const double d = sqrt(pow(o.translation[0] - gt[g].t[0], 2) +
                            pow(o.translation[1] - gt[g].t[1], 2) +
                            pow(o.translation[2] - gt[g].t[2], 2));
      if (d < best) best = d;
      /* A rotation: orthonormal rows. */
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          double dot = 0;
          for (int k = 0; k < 3; ++k)
            dot += o.rotation[3 * a + k] * o.rotation[3 * b + k];
          CHECK(fabs(dot - (a == b)) < 1e-6, "%s: rotation rows %d, %d: %g", how, a, b, dot);
        }
    }
    printf("%s: object %d translation error %.2f cm\n", how, gt[g].obj_id, best * 100);
    CHECK(best <= MAX_ERROR_M, "%s: object %d is %.3f m off (or missing)", how, gt[g].obj_id,
          best);
  }
}

/* The tracker through the C API: seeded by the detection, it reports every seeded object on the
 * same frame with a finite pose (those its cube-shaped stand-in points fit are tracked within a
 * few centimetres of the detection), and refuses bad calls with messages that name them. */
#define CUBE_POINTS (6 * 5 * 5)
static void check_tracker(pvn3d_estimator* est, const pvn3d_result* detection,
                          const pvn3d_frame* f) {
  static float cube[CUBE_POINTS * 3];
  int n = 0;
  for (int face = 0; face < 6; ++face)
    for (int a = 0; a < 5; ++a)
      for (int b = 0; b < 5; ++b, ++n) {
        const float u = -0.02f + 0.01f * a, v = -0.02f + 0.01f * b, w = face % 2 ? 0.02f : -0.02f;
        const int axis = face / 2;
        cube[3 * n + axis] = w;
        cube[3 * n + (axis + 1) % 3] = u;
        cube[3 * n + (axis + 2) % 3] = v;
      }
  const size_t classes = pvn3d_estimator_class_count(est);
  const float* points[16] = {NULL};
  size_t counts[16] = {0};
  for (size_t c = 1; c < classes && c < 16; ++c) {
    points[c] = cube;
    counts[c] = CUBE_POINTS;
  }
  pvn3d_tracker* tr = NULL;
  CHECK(pvn3d_tracker_create(est, NULL, NULL, counts, NULL, &tr) == PVN3D_ERROR_INVALID_ARGUMENT &&
            strcmp(pvn3d_last_error(), "pvn3d_tracker_create: model_points is NULL") == 0,
        "%s", pvn3d_last_error());
  pvn3d_tracker_options options;
  pvn3d_tracker_options_init(&options);
  CHECK(options.max_objects == 8 && options.iterations == 6, "tracker defaults %d, %d",
        options.max_objects, options.iterations);
  options.min_confidence = 0; /* the stand-in points fit no object well: keep every track */
  options.min_view_fraction = 0;
  if (pvn3d_tracker_create(est, &options, points, counts, NULL, &tr) != PVN3D_OK) {
    CHECK(0, "pvn3d_tracker_create: %s", pvn3d_last_error());
    return;
  }
  CHECK(pvn3d_tracker_needs_detection(tr), "a new tracker needs a detection");
  CHECK(pvn3d_tracker_seed(tr, detection, 0) == PVN3D_OK, "%s", pvn3d_last_error());
  CHECK(!pvn3d_tracker_needs_detection(tr), "a seeded tracker needs no detection");
  pvn3d_track_result* t = NULL;
  CHECK(pvn3d_tracker_track(tr, f, &t) == PVN3D_OK, "%s", pvn3d_last_error());
  if (t) {
    const size_t seeded = pvn3d_result_object_count(detection);
    CHECK(pvn3d_track_result_object_count(t) == seeded, "tracked %zu of %zu seeded objects",
          pvn3d_track_result_object_count(t), seeded);
    for (size_t i = 0; i < pvn3d_track_result_object_count(t); ++i) {
      pvn3d_tracked_object o;
      pvn3d_object_pose d;
      CHECK(pvn3d_track_result_object(t, i, &o) == PVN3D_OK, "%s", pvn3d_last_error());
      CHECK(pvn3d_result_object(detection, i, &d) == PVN3D_OK, "%s", pvn3d_last_error());
      CHECK(o.class_id == d.class_id && strcmp(o.class_name, d.class_name) == 0,
            "tracked object %zu is %s, detected %s", i, o.class_name, d.class_name);
      CHECK(o.confidence >= 0 && o.confidence <= 1, "confidence %g", o.confidence);
      const double moved = sqrt(pow(o.translation[0] - d.translation[0], 2) +
                                pow(o.translation[1] - d.translation[1], 2) +
                                pow(o.translation[2] - d.translation[2], 2));
      CHECK(isfinite(moved) && moved < 0.1, "%s moved %g m in one frame", o.class_name, moved);
      CHECK(o.lost ? strcmp(o.loss, "none") != 0 : strcmp(o.loss, "none") == 0, "lost %d, loss %s",
            o.lost, o.loss);
    }
    pvn3d_tracked_object past;
    CHECK(pvn3d_track_result_object(t, pvn3d_track_result_object_count(t), &past) ==
              PVN3D_ERROR_INVALID_ARGUMENT,
          "index past the end");
    pvn3d_track_result_destroy(t);
  }
  pvn3d_frame other = *f;
  other.width = f->width / 2;
  other.height = f->height / 2;
  CHECK(pvn3d_tracker_track(tr, &other, &t) == PVN3D_ERROR_INVALID_ARGUMENT &&
            strstr(pvn3d_last_error(), "but the tracker takes") != NULL,
        "%s", pvn3d_last_error());
  other = *f;
  other.depth_stride = (size_t)f->width * 2 + 8;
  CHECK(pvn3d_tracker_track(tr, &other, &t) == PVN3D_ERROR_INVALID_ARGUMENT &&
            strstr(pvn3d_last_error(), "packed rows") != NULL,
        "%s", pvn3d_last_error());
  CHECK(pvn3d_tracker_seed(tr, NULL, 0) == PVN3D_ERROR_INVALID_ARGUMENT &&
            strcmp(pvn3d_last_error(), "pvn3d_tracker_seed: detection is NULL") == 0,
        "%s", pvn3d_last_error());
  pvn3d_tracker_destroy(tr);
}

static void check_bad_calls(pvn3d_estimator* est, const pvn3d_frame* good) {
  pvn3d_estimator* none = NULL;
  CHECK(pvn3d_estimator_create(NULL, NULL, &none) == PVN3D_ERROR_INVALID_ARGUMENT, "NULL path");
  CHECK(strcmp(pvn3d_last_error(), "pvn3d_estimator_create: model_path is NULL") == 0, "%s",
        pvn3d_last_error());
  CHECK(pvn3d_estimator_create("/nonexistent/model.pvn3d", NULL, &none) == PVN3D_ERROR_MODEL,
        "missing model: %s", pvn3d_last_error());
  CHECK(strstr(pvn3d_last_error(), "/nonexistent/model.pvn3d") != NULL, "%s", pvn3d_last_error());
  CHECK(none == NULL, "an output written on failure");
  CHECK(strcmp(pvn3d_status_name(PVN3D_ERROR_MODEL), "PVN3D_ERROR_MODEL") == 0, "status name");

  pvn3d_frame f = *good;
  f.depth_f32 = (const float*)good->depth_u16;
  pvn3d_result* r = NULL;
  CHECK(pvn3d_estimate(est, &f, &r) == PVN3D_ERROR_INVALID_ARGUMENT, "two depths");
  CHECK(strcmp(pvn3d_last_error(),
               "pvn3d_frame: set exactly one of depth_u16 and depth_f32") == 0, "%s",
        pvn3d_last_error());
  f = *good;
  f.color_bytes = 100;
  CHECK(pvn3d_estimate(est, &f, &r) == PVN3D_ERROR_INVALID_ARGUMENT, "short colour");
  CHECK(strstr(pvn3d_last_error(), "the colour image holds 100 bytes") != NULL, "%s",
        pvn3d_last_error());
  f = *good;
  f.fx = -1;
  CHECK(pvn3d_estimate(est, &f, &r) == PVN3D_ERROR_INVALID_ARGUMENT, "negative fx");
  CHECK(strstr(pvn3d_last_error(), "fx") != NULL, "%s", pvn3d_last_error());
  CHECK(r == NULL, "an output written on failure");
  CHECK(pvn3d_wait(est, 12345, &r) == PVN3D_ERROR_INVALID_ARGUMENT, "unknown ticket");
  CHECK(strstr(pvn3d_last_error(), "ticket 12345 is not in flight") != NULL, "%s",
        pvn3d_last_error());
  int done = 0;
  CHECK(pvn3d_poll(est, 12345, &done) == PVN3D_ERROR_INVALID_ARGUMENT, "unknown ticket");
  CHECK(pvn3d_estimate(NULL, good, &r) == PVN3D_ERROR_INVALID_ARGUMENT, "NULL estimator");
  CHECK(strcmp(pvn3d_last_error(), "pvn3d_estimate: estimator is NULL") == 0, "%s",
        pvn3d_last_error());
  pvn3d_estimator_destroy(NULL);
  pvn3d_result_destroy(NULL);
}

int main(int argc, char** argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: %s MODEL RGB.png DEPTH.png CAMERA.json SCENE_GT.json\n", argv[0]);
    return 2;
  }
  CHECK(strcmp(pvn3d_version(), PVN3D_VERSION_STRING) == 0, "%s", pvn3d_version());

  int w = 0, h = 0, channels = 0, dw = 0, dh = 0;
  unsigned char* rgb = stbi_load(argv[2], &w, &h, &channels, 3);
  unsigned short* depth = stbi_load_16(argv[3], &dw, &dh, &channels, 1);
  if (!rgb || !depth || w != dw || h != dh) {
    fprintf(stderr, "c_api_test: cannot read the frame\n");
    return 2;
  }
  char* camera = read_text(argv[4]);
  char* gt_text = read_text(argv[5]);
  GroundTruth gt[MAX_OBJECTS];
  const int n_gt = read_ground_truth(gt_text, gt, MAX_OBJECTS);
  CHECK(n_gt == 5, "the sample scene holds 5 objects, read %d", n_gt);

  pvn3d_options options;
  pvn3d_options_init(&options);
  CHECK(options.frames_in_flight == 2, "default frames in flight %d", options.frames_in_flight);
  min_confidence = options.min_confidence;
  CHECK(min_confidence > 0 && min_confidence < 1, "default min_confidence %g", min_confidence);
  pvn3d_estimator* est = NULL;
  if (pvn3d_estimator_create(argv[1], &options, &est) != PVN3D_OK) {
    fprintf(stderr, "c_api_test: %s\n", pvn3d_last_error());
    return 1;
  }
  int mw = 0, mh = 0;
  CHECK(pvn3d_estimator_model_size(est, &mw, &mh) == PVN3D_OK && mw == 160 && mh == 120,
        "model size %d x %d", mw, mh);
  const char* name = NULL;
  CHECK(pvn3d_estimator_class_name(est, 0, &name) == PVN3D_OK && strcmp(name, "background") == 0,
        "class 0: %s", name ? name : "(none)");
  CHECK(pvn3d_estimator_class_count(est) == 6, "%zu classes", pvn3d_estimator_class_count(est));

  pvn3d_frame f;
  pvn3d_frame_init(&f);
  f.width = w;
  f.height = h;
  f.color = rgb;
  f.color_bytes = (size_t)w * h * 3;
  f.color_format = PVN3D_COLOR_RGB8;
  f.depth_u16 = depth;
  f.depth_bytes = (size_t)w * h * 2;
  f.fx = (float)json_number(camera, "fx");
  f.fy = (float)json_number(camera, "fy");
  f.cx = (float)json_number(camera, "cx");
  f.cy = (float)json_number(camera, "cy");
  f.depth_scale = (float)(1000.0 / json_number(camera, "depth_scale")); /* BOP: mm per unit */

  pvn3d_result* r = NULL;
  CHECK(pvn3d_estimate(est, &f, &r) == PVN3D_OK, "%s", pvn3d_last_error());
  if (r) {
    check_poses(r, gt, n_gt, "estimate");
    check_tracker(est, r, &f);
    pvn3d_object_pose o;
    CHECK(pvn3d_result_object(r, pvn3d_result_object_count(r), &o) ==
              PVN3D_ERROR_INVALID_ARGUMENT,
          "index past the end");
    pvn3d_result_destroy(r);
  }

  uint64_t t1 = 0, t2 = 0;
  CHECK(pvn3d_submit(est, &f, &t1) == PVN3D_OK, "%s", pvn3d_last_error());
  CHECK(pvn3d_submit(est, &f, &t2) == PVN3D_OK && t2 == t1 + 1, "%s", pvn3d_last_error());
  int done = 0;
  CHECK(pvn3d_poll(est, t2, &done) == PVN3D_OK, "%s", pvn3d_last_error());
  pvn3d_result *r1 = NULL, *r2 = NULL;
  CHECK(pvn3d_wait(est, t2, &r2) == PVN3D_OK, "%s", pvn3d_last_error());
  CHECK(pvn3d_wait(est, t1, &r1) == PVN3D_OK, "%s", pvn3d_last_error());
  if (r1 && r2) {
    check_poses(r1, gt, n_gt, "submit/wait, first");
    check_poses(r2, gt, n_gt, "submit/wait, second");
  }
  pvn3d_result_destroy(r1);
  pvn3d_result_destroy(r2);

  check_bad_calls(est, &f);
  pvn3d_estimator_destroy(est);

  /* fp16 features: the same objects within the same bounds; a precision that is not one is
     refused by name. */
  CHECK(options.precision == PVN3D_PRECISION_AUTO, "default precision %d", options.precision);
  options.precision = 7;
  est = NULL;
  CHECK(pvn3d_estimator_create(argv[1], &options, &est) == PVN3D_ERROR_INVALID_ARGUMENT &&
            est == NULL && strstr(pvn3d_last_error(), "options->precision = 7") != NULL,
        "precision 7: %s", pvn3d_last_error());
  options.precision = PVN3D_PRECISION_FP16;
  if (pvn3d_estimator_create(argv[1], &options, &est) == PVN3D_OK) {
    pvn3d_result* r16 = NULL;
    CHECK(pvn3d_estimate(est, &f, &r16) == PVN3D_OK, "fp16: %s", pvn3d_last_error());
    if (r16) check_poses(r16, gt, n_gt, "estimate, fp16");
    pvn3d_result_destroy(r16);
    pvn3d_estimator_destroy(est);
  } else {
    CHECK(strstr(pvn3d_last_error(), "storageBuffer16BitAccess") != NULL, "fp16: %s",
          pvn3d_last_error());
  }
  free(camera);
  free(gt_text);
  stbi_image_free(rgb);
  stbi_image_free(depth);
  if (failures) {
    printf("c_api_test: %d checks FAILED\n", failures);
    return 1;
  }
  printf("c_api_test: PASSED\n");
  return 0;
}
