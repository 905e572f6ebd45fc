// The device part of the tracker's point-to-plane ICP (host/tracker/): per tracked object, the
// normal equations of one step with projective data association against a depth image
// (track_normal_equations), and their solve into the next pose (track_solve). A frame's
// iterations are a chain of these two ops in one graph, so one submission runs them all.
//
// Inputs of track_normal_equations:
//   depth  [ceil(H W / 2)] i32: raw u16 depth, two to a word, little-endian (kernels/image_ops.h)
//   camera [8] f32: kernels/camera.h's camera tensor (intrinsics and depth scale)
//   poses  [S, 16] f32 per slot: R (9, row-major, object -> camera), t (3, metres), active flag
//          (0 / 1), class (a row of model), 2 unused
//   model  [classes, M, 8] f32: per model point x y z 0, nx ny nz has_normal (object frame)
//   counts [classes] i32: model points per class
// Output: sums [S, 36] f32: the 6x6 system's upper triangle (21, row order), J^T W r (6), then the
//   counts of kTrackSumWords' layout below. Inactive slots and unknown classes give zeros.
//
// track_solve: poses [S, 16], sums [S, 36] -> the next poses [S, 16] (see
// shaders/track_solve.comp).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/graph.h"

namespace pvn3d::kernels {

constexpr int kTrackPoseWords = 16;
constexpr int kTrackModelWords = 8;
constexpr int kTrackSumWords = 36;
// Word indices of a sums row past the normal equations.
constexpr int kTrackAtb = 21;         // J^T W r, 6 words
constexpr int kTrackResidual2 = 27;   // sum of r^2 over the inliers (unweighted)
constexpr int kTrackInliers = 28;     // pairs fitted (within the gate, |r| < tukey_c)
constexpr int kTrackFront = 29;       // model points facing the camera (all, if no normals)
constexpr int kTrackInView = 30;      // ... of those, in front of the camera and in the image
constexpr int kTrackMeasured = 31;    // ... of those, at a pixel with depth and a normal
constexpr int kTrackSeeThrough = 32;  // ... of those, where the camera sees behind the object
constexpr int kTrackOccluded = 33;    // ... of those, where something is in front of it
constexpr int64_t kTrackMaxModelPoints = 60000;

struct TrackAssociation {
  int width = 0, height = 0;
  float gate = 0.02f;     // metres
  float tukey_c = 0.01f;  // metres
  float edge = 0.02f;     // metres
  float min_z = 0.01f;    // metres
  // Fit along the model point's normal (rotated by the pose) where the model has normals, rather
  // than along the normal taken from the depth image (which still decides that the pixel is
  // measured). Depth-image normals from neighbouring pixels are noisy at low resolution.
  bool model_normals = false;
};

struct TrackStep {
  float min_inliers = 12;
  float damping = 1e-4f;
  float max_rotation = 0.3f;      // radians per step
  float max_translation = 0.05f;  // metres per step
};

class TrackNormalEquationsOp : public Op {
 public:
  explicit TrackNormalEquationsOp(TrackAssociation a);
  std::string type() const override { return "track_normal_equations"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  TrackAssociation a_;
};

class TrackSolveOp : public Op {
 public:
  explicit TrackSolveOp(TrackStep s);
  std::string type() const override { return "track_solve"; }
  std::vector<TensorDesc> infer(const std::vector<TensorDesc>& in) const override;
  void record(OpRecorder& rec, const std::vector<BoundTensor>& in,
              const std::vector<BoundTensor>& out) const override;

 private:
  TrackStep s_;
};

TensorId add_track_normal_equations(Graph& g, const std::string& name, TensorId depth,
                                    TensorId camera, TensorId poses, TensorId model,
                                    TensorId counts, const TrackAssociation& a);
TensorId add_track_solve(Graph& g, const std::string& name, TensorId poses, TensorId sums,
                         const TrackStep& s);

// CPU references: the same per-point float arithmetic as the shaders, sums accumulated in double.
std::vector<float> track_normal_equations_reference(
    std::span<const int32_t> depth, std::span<const float> camera, std::span<const float> poses,
    std::span<const float> model, std::span<const int32_t> counts, const TrackAssociation& a);
std::vector<float> track_solve_reference(std::span<const float> poses, std::span<const float> sums,
                                         const TrackStep& s);

}  // namespace pvn3d::kernels
