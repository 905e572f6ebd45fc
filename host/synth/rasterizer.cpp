#include "host/synth/rasterizer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pvn3d::synth {

namespace {

struct ClipVertex {
  Eigen::Vector3f p;     // camera space
  Eigen::Vector3f bary;  // barycentric coordinates in the original triangle
};

struct ScreenVertex {
  double x, y, inv_z;
  Eigen::Vector3f bary;
};

// Sutherland-Hodgman against z >= near: a triangle becomes 0, 3 or 4 vertices. The crossing
// point is always computed from the inside vertex, so two triangles sharing a clipped edge get
// bit-identical points and no crack opens between them.
int clip_near(const std::array<ClipVertex, 3>& in, std::array<ClipVertex, 4>& out) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const ClipVertex& a = in[i];
    const ClipVertex& b = in[(i + 1) % 3];
    const bool a_in = a.p.z() >= kNearPlane, b_in = b.p.z() >= kNearPlane;
    if (a_in) out[n++] = a;
    if (a_in != b_in) {
      const ClipVertex& inside = a_in ? a : b;
      const ClipVertex& outside = a_in ? b : a;
      const float s = (kNearPlane - inside.p.z()) / (outside.p.z() - inside.p.z());
      out[n++] = {inside.p + s * (outside.p - inside.p),
                  inside.bary + s * (outside.bary - inside.bary)};
    }
  }
  return n;
}

// Calls fn(index, z, bary) for every pixel centre inside the screen triangle.
template <typename Fn>
void scan_triangle(const ScreenVertex& v0, const ScreenVertex& v1, const ScreenVertex& v2, int w,
                   int h, Fn&& fn) {
  const double area = (v1.x - v0.x) * (v2.y - v0.y) - (v1.y - v0.y) * (v2.x - v0.x);
  if (!(std::abs(area) > 1e-12)) return;  // degenerate (or NaN)
  const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({v0.x, v1.x, v2.x}))));
  const int x1 = std::min(w - 1, static_cast<int>(std::floor(std::max({v0.x, v1.x, v2.x}))));
  const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({v0.y, v1.y, v2.y}))));
  const int y1 = std::min(h - 1, static_cast<int>(std::floor(std::max({v0.y, v1.y, v2.y}))));
  if (x0 > x1 || y0 > y1) return;
  // The three edge functions are evaluated directly (not one as 1 - the others): a pixel on an
  // edge shared by two triangles gets exactly opposite values in the two, so it is drawn by at
  // least one of them and no crack opens.
  const double sign = area > 0 ? 1.0 : -1.0;
  const double inv_area = 1.0 / std::abs(area);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double e0 = sign * ((v1.x - x) * (v2.y - y) - (v1.y - y) * (v2.x - x));
      const double e1 = sign * ((v2.x - x) * (v0.y - y) - (v2.y - y) * (v0.x - x));
      const double e2 = sign * ((v0.x - x) * (v1.y - y) - (v0.y - y) * (v1.x - x));
      if (e0 < 0 || e1 < 0 || e2 < 0) continue;
      const double l0 = e0 * inv_area, l1 = e1 * inv_area, l2 = e2 * inv_area;
      const double inv_z = l0 * v0.inv_z + l1 * v1.inv_z + l2 * v2.inv_z;
      const double z = 1.0 / inv_z;
      // Perspective-correct weights of the three screen vertices.
      const float w0 = static_cast<float>(l0 * v0.inv_z * z),
                  w1 = static_cast<float>(l1 * v1.inv_z * z);
      const float w2 = 1.f - w0 - w1;
      fn(static_cast<size_t>(y) * w + x, static_cast<float>(z),
         Eigen::Vector3f(w0 * v0.bary + w1 * v1.bary + w2 * v2.bary));
    }
  }
}

template <typename Fn>
void draw_mesh(const PinholeCamera& cam, const Mesh& mesh, const Eigen::Matrix3f& R,
               const Eigen::Vector3f& t, Fn&& fn) {
  std::vector<Eigen::Vector3f> pc(mesh.positions.size());
  for (size_t i = 0; i < pc.size(); ++i)
    pc[i] = R * mesh.positions[i] + t;
  const std::array<Eigen::Vector3f, 3> corner = {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 1, 0),
                                                 Eigen::Vector3f(0, 0, 1)};
  auto project = [&](const ClipVertex& v) {
    const double iz = 1.0 / v.p.z();
    return ScreenVertex{cam.fx * v.p.x() * iz + cam.cx, cam.fy * v.p.y() * iz + cam.cy, iz, v.bary};
  };
  for (size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const auto& tr = mesh.triangles[ti];
    const std::array<ClipVertex, 3> v = {ClipVertex{pc[tr[0]], corner[0]},
                                         ClipVertex{pc[tr[1]], corner[1]},
                                         ClipVertex{pc[tr[2]], corner[2]}};
    auto per_pixel = [&](size_t idx, float z, const Eigen::Vector3f& bary) {
      fn(ti, idx, z, bary);
    };
    if (v[0].p.z() >= kNearPlane && v[1].p.z() >= kNearPlane && v[2].p.z() >= kNearPlane) {
      scan_triangle(project(v[0]), project(v[1]), project(v[2]), cam.width, cam.height, per_pixel);
      continue;
    }
    std::array<ClipVertex, 4> c;
    const int n = clip_near(v, c);
    for (int k = 1; k + 1 < n; ++k)
      scan_triangle(project(c[0]), project(c[k]), project(c[k + 1]), cam.width, cam.height,
                    per_pixel);
  }
}

}  // namespace

GBuffer::GBuffer(int w, int h) : width(w), height(h) {
  const size_t n = static_cast<size_t>(w) * h;
  depth.resize(n);
  id.resize(n);
  tri.resize(n);
  b1.resize(n);
  b2.resize(n);
  clear();
}

void GBuffer::clear() {
  std::fill(depth.begin(), depth.end(), std::numeric_limits<float>::infinity());
  std::fill(id.begin(), id.end(), -1);
  std::fill(tri.begin(), tri.end(), -1);
  std::fill(b1.begin(), b1.end(), 0.f);
  std::fill(b2.begin(), b2.end(), 0.f);
}

void rasterize(const PinholeCamera& camera, const Mesh& mesh, const Eigen::Matrix3f& R,
               const Eigen::Vector3f& t, int32_t id, GBuffer& g) {
  draw_mesh(camera, mesh, R, t, [&](size_t tri, size_t idx, float z, const Eigen::Vector3f& b) {
    if (!(z < g.depth[idx])) return;
    g.depth[idx] = z;
    g.id[idx] = id;
    g.tri[idx] = static_cast<int32_t>(tri);
    g.b1[idx] = b.y();
    g.b2[idx] = b.z();
  });
}

void rasterize_depth(const PinholeCamera& camera, const Mesh& mesh, const Eigen::Matrix3f& R,
                     const Eigen::Vector3f& t, std::vector<float>& depth) {
  draw_mesh(camera, mesh, R, t, [&](size_t, size_t idx, float z, const Eigen::Vector3f&) {
    if (z < depth[idx]) depth[idx] = z;
  });
}

size_t rasterize_coverage(const PinholeCamera& camera, const Mesh& mesh, const Eigen::Matrix3f& R,
                          const Eigen::Vector3f& t, std::vector<uint8_t>& mask) {
  size_t marked = 0;
  draw_mesh(camera, mesh, R, t, [&](size_t, size_t idx, float, const Eigen::Vector3f&) {
    if (mask[idx] == 0) ++marked;
    mask[idx] = 255;
  });
  return marked;
}

}  // namespace pvn3d::synth
