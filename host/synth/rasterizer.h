// A z-buffer triangle rasteriser on the CPU: per-triangle bounding boxes, edge functions sampled
// at pixel centres, near-plane clipping, perspective-correct barycentrics. It records, per pixel,
// which triangle of which draw is nearest; shading happens afterwards, once per visible pixel.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "host/mesh/mesh.h"
#include "host/synth/camera.h"

namespace pvn3d::synth {

constexpr float kNearPlane = 0.02f;  // metres

struct GBuffer {
  int width = 0, height = 0;
  std::vector<float> depth;   // camera z in metres; +infinity where nothing was drawn
  std::vector<int32_t> id;    // the draw id, -1 where nothing was drawn
  std::vector<int32_t> tri;   // triangle index within the draw's mesh
  std::vector<float> b1, b2;  // perspective-correct barycentrics of the triangle's vertices 1, 2
  GBuffer(int w, int h);
  void clear();
};

// Draws `mesh` posed by (R, t) (model -> camera) into `g` with z-test.
void rasterize(const PinholeCamera& camera, const Mesh& mesh, const Eigen::Matrix3f& R,
               const Eigen::Vector3f& t, int32_t id, GBuffer& g);

// Writes the nearest camera z of the posed mesh into `depth` (width x height, row-major), where
// it is nearer than what `depth` holds; clear it to +infinity first. Depth only: what a
// renderer for pose errors (VSD) needs.
void rasterize_depth(const PinholeCamera& camera, const Mesh& mesh, const Eigen::Matrix3f& R,
                     const Eigen::Vector3f& t, std::vector<float>& depth);

// Marks (sets to 255) every pixel that the posed mesh covers, ignoring occlusion: the full
// silhouette of BOP's mask/. Returns the number of newly marked pixels.
size_t rasterize_coverage(const PinholeCamera& camera, const Mesh& mesh, const Eigen::Matrix3f& R,
                          const Eigen::Vector3f& t, std::vector<uint8_t>& mask);

}  // namespace pvn3d::synth
