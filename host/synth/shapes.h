// Procedural meshes for the synthetic objects, in metres with z up. Each builder gives exact
// vertex normals (creases are split into separate vertices) and faces wound counter-clockwise
// seen from outside. Surfaces are tessellated finely (about `spacing` between vertices) because
// the vertices double as the model points of ADD and carry the texture as vertex colours.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "host/mesh/mesh.h"

namespace pvn3d::synth {

// An axis-aligned box centred at the origin.
Mesh make_box(const Eigen::Vector3f& size, float spacing);

// The plane z = 0 facing +z, centred at the origin.
Mesh make_plane(float size_x, float size_y, float spacing);

// A surface of revolution about z: `profile` is a polyline of (r, z) points, traversed so that
// the solid is on its left; each segment gets its own rings (a crease at every profile point).
// A point with r = 0 becomes a single pole vertex.
Mesh make_lathe(const std::vector<Eigen::Vector2f>& profile, int segments, float spacing);

// A tube of radius `radius` along a polyline `path` lying in the x-z plane (open ends).
Mesh make_tube(const std::vector<Eigen::Vector3f>& path, float radius, int segments);

// A simple polygon in the x-z plane (counter-clockwise seen from -y, i.e. with x right and z up)
// extruded along y from -width/2 to +width/2, with ear-clipped caps.
Mesh make_extrusion(const std::vector<Eigen::Vector2f>& polygon, float width, float spacing);

// Appends `b` to `a`.
void append_mesh(Mesh& a, const Mesh& b);

// Flips each triangle whose winding disagrees with its vertex normals.
void orient_to_normals(Mesh& mesh);

// Ear-clipping triangulation of a simple counter-clockwise polygon (exposed for tests).
std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<Eigen::Vector2f>& poly);

}  // namespace pvn3d::synth
