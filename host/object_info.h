// What the model file needs to know about one object (docs/model-format.md, `objects` entry),
// computed from its mesh as PVN3D's gen_obj_info.py does (docs/pvn3d-notes.md section 6.5),
// except that the farthest-point sampling starts deterministically:
//   keypoints  8 farthest points over the mesh vertices; the first is the vertex farthest from
//              the bbox centre, each next one maximises the distance to those picked (ties: the
//              lowest vertex index), so the same mesh always gives the same keypoints
//   corners    the axis-aligned bounding box, x slowest, z fastest: (min,min,min), (min,min,max),
//              (min,max,min), ..., (max,max,max)
//   center     the bbox centre (the mean of the corners: the 9th point of the pose fit)
//   radius     half the bbox diagonal
//   diameter   the largest distance between two vertices
//   surface    (optional) points spread evenly over the surface, each with its outward normal,
//              and the total area: what a posed object should look like to a depth camera, for
//              checking a pose against the observed depth (host/pose/pose_verifier.h)
// Everything in metres, object frame.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "host/mesh/mesh.h"

namespace pvn3d {

struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points, normals;  // normals: unit, outward (the faces' winding)
  double area = 0;                               // of the whole surface, m^2
};

struct ObjectGeometry {
  std::vector<Eigen::Vector3d> keypoints;
  std::array<Eigen::Vector3d, 8> corners;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0, diameter = 0;
  SurfaceSamples surface;  // empty unless asked for
};

// The surface samples of a model file entry: at most this many points.
constexpr size_t kMaxSurfacePoints = 4096;

// `count` points spread evenly over the triangles: 16 x count points drawn uniformly by area from
// a fixed-seed generator (the same mesh always gives the same points), then `count` of them by
// farthest-point sampling. Normals are the triangles' own (counter-clockwise = outward), turned
// to agree with the vertex normals where the mesh has them. Throws std::invalid_argument for a
// mesh without area or a count outside 1..kMaxSurfacePoints.
SurfaceSamples surface_samples(const Mesh& mesh, double metres_per_unit, size_t count);

// Indices of `k` farthest points, starting at `start`; ties go to the lowest index.
std::vector<size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points, size_t k,
                                            size_t start);

// `metres_per_unit` converts the mesh's units (0.001 for a BOP model in millimetres).
// Throws std::invalid_argument when the mesh has fewer than `num_keypoints` vertices.
// `surface_points` > 0 fills `surface` (surface_samples).
ObjectGeometry object_geometry(const Mesh& mesh, double metres_per_unit, size_t num_keypoints = 8,
                               size_t surface_points = 0);

// {"name", "keypoints", "corners", "center", "radius", "diameter", "symmetric"} and, when the
// geometry has surface samples, "surface": {"area", "points", "normals"}
nlohmann::json object_entry_json(const ObjectGeometry& g, const std::string& name, bool symmetric);

}  // namespace pvn3d
