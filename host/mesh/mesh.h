// A triangle mesh as read from or written to a model file. Units are whatever the file holds:
// BOP models are millimetres, PVN3D works in metres; callers convert and say so.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace pvn3d {

struct Mesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;            // empty, or one per position
  std::vector<std::array<uint8_t, 3>> colors;      // empty, or one RGB per position
  std::vector<std::array<uint32_t, 3>> triangles;  // indices into positions
};

// Area-weighted vertex normals from the triangles (a vertex in no triangle gets (0, 0, 0)).
void compute_vertex_normals(Mesh& mesh);

// Axis-aligned bounds of the positions; throws std::invalid_argument for an empty mesh.
struct Bounds {
  Eigen::Vector3d min, max;
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
  Eigen::Vector3d size() const { return max - min; }
};
Bounds mesh_bounds(const Mesh& mesh);

// The largest distance between two vertices (exact; prunes pairs that cannot beat the best).
double mesh_diameter(const Mesh& mesh);

// PLY (ascii, binary little or big endian) or OFF, chosen by the file extension. Errors name the
// file and the element, property or line that is wrong (truncated data, bad indices, ...).
Mesh read_mesh(const std::string& path);
Mesh read_ply(const std::string& path);
Mesh read_off(const std::string& path);

// Binary little-endian PLY: float x y z, float nx ny nz and uchar red green blue when present,
// faces as `list uchar int vertex_indices`.
void write_ply(const std::string& path, const Mesh& mesh, const std::vector<std::string>& comments);

}  // namespace pvn3d
