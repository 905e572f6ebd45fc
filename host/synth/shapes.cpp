#include "host/synth/shapes.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pvn3d::synth {

namespace {

constexpr float kTwoPi = 6.2831853071795864f;

int steps(float length, float spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-4f)));
}

uint32_t next_index(const Mesh& m) {
  return static_cast<uint32_t>(m.positions.size());
}

// A grid over the parallelogram corner + a u + b v (a, b in [0, 1]) with normal n.
void add_grid(Mesh& m, const Eigen::Vector3f& corner, const Eigen::Vector3f& u,
              const Eigen::Vector3f& v, const Eigen::Vector3f& n, float spacing) {
  const int nu = steps(u.norm(), spacing), nv = steps(v.norm(), spacing);
  const uint32_t base = next_index(m);
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      m.positions.push_back(corner + u * (static_cast<float>(i) / nu) +
                            v * (static_cast<float>(j) / nv));
      m.normals.push_back(n);
    }
  }
  auto id = [&](int i, int j) { return base + static_cast<uint32_t>(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
}

float cross2(const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  return a.x() * b.y() - a.y() * b.x();
}

bool inside_triangle(const Eigen::Vector2f& p, const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                     const Eigen::Vector2f& c) {
  return cross2(b - a, p - a) >= 0 && cross2(c - b, p - b) >= 0 && cross2(a - c, p - c) >= 0;
}

}  // namespace

void append_mesh(Mesh& a, const Mesh& b) {
  const uint32_t base = next_index(a);
  const bool normals =
      a.normals.size() == a.positions.size() && b.normals.size() == b.positions.size();
  const bool colors =
      a.colors.size() == a.positions.size() && b.colors.size() == b.positions.size();
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  if (normals) {
    a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  } else {
    a.normals.clear();
  }
  if (colors) {
    a.colors.insert(a.colors.end(), b.colors.begin(), b.colors.end());
  } else {
    a.colors.clear();
  }
  for (const auto& t : b.triangles)
    a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

void orient_to_normals(Mesh& mesh) {
  if (mesh.normals.size() != mesh.positions.size()) return;
  for (auto& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.positions[t[0]];
    const Eigen::Vector3f fn = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
    const Eigen::Vector3f vn = mesh.normals[t[0]] + mesh.normals[t[1]] + mesh.normals[t[2]];
    if (fn.dot(vn) < 0) std::swap(t[1], t[2]);
  }
}

Mesh make_box(const Eigen::Vector3f& size, float spacing) {
  Mesh m;
  const Eigen::Vector3f h = size / 2;
  const Eigen::Vector3f X = Eigen::Vector3f::UnitX(), Y = Eigen::Vector3f::UnitY(),
                        Z = Eigen::Vector3f::UnitZ();
  struct Face {
    Eigen::Vector3f n, u, v;  // u x v = n
  };
  const Face faces[] = {{X, Y, Z}, {-X, Z, Y}, {Y, Z, X}, {-Y, X, Z}, {Z, X, Y}, {-Z, Y, X}};
  for (const Face& f : faces) {
    const Eigen::Vector3f U = f.u.cwiseProduct(size), V = f.v.cwiseProduct(size);
    const Eigen::Vector3f centre = f.n.cwiseProduct(h);
    add_grid(m, centre - U / 2 - V / 2, U, V, f.n, spacing);
  }
  return m;
}

Mesh make_plane(float size_x, float size_y, float spacing) {
  Mesh m;
  add_grid(m, Eigen::Vector3f(-size_x / 2, -size_y / 2, 0), Eigen::Vector3f(size_x, 0, 0),
           Eigen::Vector3f(0, size_y, 0), Eigen::Vector3f::UnitZ(), spacing);
  return m;
}

Mesh make_lathe(const std::vector<Eigen::Vector2f>& profile, int segments, float spacing) {
  Mesh m;
  for (size_t s = 0; s + 1 < profile.size(); ++s) {
    const Eigen::Vector2f p0 = profile[s], p1 = profile[s + 1];
    const Eigen::Vector2f d = p1 - p0;
    if (d.norm() == 0 || (p0.x() == 0 && p1.x() == 0)) continue;
    const Eigen::Vector2f n2 = Eigen::Vector2f(d.y(), -d.x()).normalized();  // solid on the left
    const int ns = steps(d.norm(), spacing);
    std::vector<uint32_t> prev;
    for (int k = 0; k <= ns; ++k) {
      const Eigen::Vector2f p = p0 + d * (static_cast<float>(k) / ns);
      std::vector<uint32_t> ring;
      if (p.x() <= 1e-7f) {
        ring.push_back(next_index(m));
        m.positions.emplace_back(0.f, 0.f, p.y());
        m.normals.emplace_back(0.f, 0.f, n2.y() >= 0 ? 1.f : -1.f);
      } else {
        for (int j = 0; j < segments; ++j) {
          const float phi = kTwoPi * static_cast<float>(j) / segments;
          ring.push_back(next_index(m));
          m.positions.emplace_back(p.x() * std::cos(phi), p.x() * std::sin(phi), p.y());
          m.normals.emplace_back(n2.x() * std::cos(phi), n2.x() * std::sin(phi), n2.y());
        }
      }
      if (!prev.empty()) {
        if (prev.size() == 1 && ring.size() > 1) {
          for (int j = 0; j < segments; ++j)
            m.triangles.push_back({prev[0], ring[j], ring[(j + 1) % segments]});
        } else if (ring.size() == 1 && prev.size() > 1) {
          for (int j = 0; j < segments; ++j)
            m.triangles.push_back({prev[j], prev[(j + 1) % segments], ring[0]});
        } else if (ring.size() > 1) {
          for (int j = 0; j < segments; ++j) {
            const int jn = (j + 1) % segments;
            m.triangles.push_back({prev[j], prev[jn], ring[jn]});
            m.triangles.push_back({prev[j], ring[jn], ring[j]});
          }
        }
      }
      prev = std::move(ring);
    }
  }
  orient_to_normals(m);
  return m;
}

Mesh make_tube(const std::vector<Eigen::Vector3f>& path, float radius, int segments) {
  if (path.size() < 2) throw std::invalid_argument("make_tube: the path needs two points");
  Mesh m;
  const Eigen::Vector3f B = Eigen::Vector3f::UnitY();
  for (size_t k = 0; k < path.size(); ++k) {
    const Eigen::Vector3f T =
        (path[std::min(k + 1, path.size() - 1)] - path[k == 0 ? 0 : k - 1]).normalized();
    const Eigen::Vector3f N = T.cross(B).normalized();
    for (int j = 0; j < segments; ++j) {
      const float th = kTwoPi * static_cast<float>(j) / segments;
      const Eigen::Vector3f dir = std::cos(th) * N + std::sin(th) * B;
      m.positions.push_back(path[k] + radius * dir);
      m.normals.push_back(dir);
    }
    if (k > 0) {
      const uint32_t a = static_cast<uint32_t>((k - 1) * segments),
                     b = static_cast<uint32_t>(k * segments);
      for (int j = 0; j < segments; ++j) {
        const uint32_t jn = static_cast<uint32_t>((j + 1) % segments);
        m.triangles.push_back({a + j, a + jn, b + jn});
        m.triangles.push_back({a + j, b + jn, b + j});
      }
    }
  }
  orient_to_normals(m);
  return m;
}

std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<Eigen::Vector2f>& poly) {
  std::vector<uint32_t> left(poly.size());
  for (size_t i = 0; i < poly.size(); ++i)
    left[i] = static_cast<uint32_t>(i);
  std::vector<std::array<uint32_t, 3>> out;
  while (left.size() > 3) {
    bool clipped = false;
    for (size_t i = 0; i < left.size(); ++i) {
      const uint32_t a = left[(i + left.size() - 1) % left.size()], b = left[i],
                     c = left[(i + 1) % left.size()];
      if (cross2(poly[b] - poly[a], poly[c] - poly[b]) <= 0) continue;  // reflex or flat
      bool empty = true;
      for (uint32_t o : left) {
        if (o != a && o != b && o != c && inside_triangle(poly[o], poly[a], poly[b], poly[c])) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      left.erase(left.begin() + static_cast<long>(i));
      clipped = true;
      break;
    }
    if (!clipped) throw std::invalid_argument("triangulate_polygon: not a simple CCW polygon");
  }
  if (left.size() == 3) out.push_back({left[0], left[1], left[2]});
  return out;
}

Mesh make_extrusion(const std::vector<Eigen::Vector2f>& polygon, float width, float spacing) {
  Mesh m;
  const float h = width / 2;
  const auto tris = triangulate_polygon(polygon);
  for (float side : {-1.f, 1.f}) {
    const uint32_t base = next_index(m);
    for (const auto& p : polygon) {
      m.positions.emplace_back(p.x(), side * h, p.y());
      m.normals.emplace_back(0.f, side, 0.f);
    }
    for (const auto& t : tris)
      m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2f p = polygon[i], q = polygon[(i + 1) % polygon.size()];
    const Eigen::Vector2f d = q - p;
    const Eigen::Vector2f n = Eigen::Vector2f(d.y(), -d.x()).normalized();  // outward for CCW
    add_grid(m, Eigen::Vector3f(p.x(), -h, p.y()), Eigen::Vector3f(d.x(), 0, d.y()),
             Eigen::Vector3f(0, width, 0), Eigen::Vector3f(n.x(), 0, n.y()), spacing);
  }
  orient_to_normals(m);
  return m;
}

}  // namespace pvn3d::synth
