#include "host/mesh/resample.h"
#include "runtime/error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace pvn3d {

namespace {

constexpr size_t kMaxRefinedVertices = 20'000'000;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) { parent[find(a)] = find(b); }
};

// Points hashed into cubic cells of size `cell`; for_near visits the ids in the 27 cells around a
// point, which hold every point closer than `cell`.
class PointGrid {
 public:
  explicit PointGrid(float cell) : inv_(1.0 / cell) {}
  void insert(const Eigen::Vector3f& p, uint32_t id) { cells_[key(cell_of(p))].push_back(id); }
  template <typename Fn>
  void for_near(const Eigen::Vector3f& p, Fn&& fn) const {
    const auto c = cell_of(p);
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (uint32_t id : it->second)
            fn(id);
        }
  }

 private:
  std::array<int64_t, 3> cell_of(const Eigen::Vector3f& p) const {
    return {static_cast<int64_t>(std::floor(p.x() * inv_)),
            static_cast<int64_t>(std::floor(p.y() * inv_)),
            static_cast<int64_t>(std::floor(p.z() * inv_))};
  }
  // 21 bits per axis; cells that collide only cost a distance test.
  static uint64_t key(const std::array<int64_t, 3>& c) {
    const auto b = [](int64_t v) { return static_cast<uint64_t>(v) & 0x1FFFFFu; };
    return (b(c[0]) << 42) | (b(c[1]) << 21) | b(c[2]);
  }
  double inv_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

struct TriangleHash {
  size_t operator()(const std::array<uint32_t, 3>& t) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t v : t)
      h = (h ^ v) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};

std::array<uint32_t, 3> sorted(std::array<uint32_t, 3> t) {
  std::sort(t.begin(), t.end());
  return t;
}

uint64_t edge_key(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(a) << 32) | b;
}

bool has_colors(const Mesh& m) {
  return !m.positions.empty() && m.colors.size() == m.positions.size();
}

// Splits every edge longer than `max_edge` at its midpoint (one shared vertex per edge), each
// triangle by the pattern of its split edges, until no edge is longer. Conforming: both
// triangles of an edge split it at the same vertex.
void refine(Mesh& m, float max_edge) {
  const float max2 = max_edge * max_edge;
  const bool colors = has_colors(m);
  for (int pass = 0;; ++pass) {
    if (pass > 64) throw Error("resample: edge refinement did not converge");
    std::unordered_map<uint64_t, uint32_t> mid;
    for (const auto& t : m.triangles) {
      for (int i = 0; i < 3; ++i) {
        const uint32_t a = t[i], b = t[(i + 1) % 3];
        if ((m.positions[a] - m.positions[b]).squaredNorm() <= max2) continue;
        const uint64_t k = edge_key(a, b);
        if (mid.count(k)) continue;
        mid[k] = static_cast<uint32_t>(m.positions.size());
        m.positions.push_back(0.5f * (m.positions[a] + m.positions[b]));
        if (colors) {
          std::array<uint8_t, 3> c{};
          for (int ch = 0; ch < 3; ++ch)
            c[ch] = static_cast<uint8_t>((m.colors[a][ch] + m.colors[b][ch] + 1) / 2);
          m.colors.push_back(c);
        }
        if (m.positions.size() > kMaxRefinedVertices) {
          throw std::invalid_argument("resample: the spacing is too small for this mesh (over " +
                                      std::to_string(kMaxRefinedVertices) + " refined vertices)");
        }
      }
    }
    if (mid.empty()) return;
    std::vector<std::array<uint32_t, 3>> next;
    next.reserve(m.triangles.size() * 2);
    for (const auto& t : m.triangles) {
      std::array<uint32_t, 3> e{};  // midpoint of edge (t[i], t[i + 1]), or kNone
      int marked = 0;
      for (int i = 0; i < 3; ++i) {
        const auto it = mid.find(edge_key(t[i], t[(i + 1) % 3]));
        e[i] = it == mid.end() ? kNone : it->second;
        marked += e[i] != kNone;
      }
      if (marked == 0) {
        next.push_back(t);
      } else if (marked == 3) {
        next.push_back({t[0], e[0], e[2]});
        next.push_back({e[0], t[1], e[1]});
        next.push_back({e[2], e[1], t[2]});
        next.push_back({e[0], e[1], e[2]});
      } else if (marked == 1) {
        const int k = e[0] != kNone ? 0 : e[1] != kNone ? 1 : 2;
        const uint32_t a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3], ab = e[k];
        next.push_back({a, ab, c});
        next.push_back({ab, b, c});
      } else {
        // Edges (a, b) and (b, c) split, (c, a) not: a corner at b and a quad cut along its
        // shorter diagonal.
        const int k = e[0] == kNone ? 0 : e[1] == kNone ? 1 : 2;  // the unsplit edge
        const uint32_t c = t[k], a = t[(k + 1) % 3], b = t[(k + 2) % 3];
        const uint32_t ab = e[(k + 1) % 3], bc = e[(k + 2) % 3];
        next.push_back({ab, b, bc});
        if ((m.positions[a] - m.positions[bc]).squaredNorm() <=
            (m.positions[c] - m.positions[ab]).squaredNorm()) {
          next.push_back({a, ab, bc});
          next.push_back({a, bc, c});
        } else {
          next.push_back({a, ab, c});
          next.push_back({ab, bc, c});
        }
      }
    }
    m.triangles = std::move(next);
  }
}

// A vertex lying inside another triangle's edge (a T-junction: an edge of one face meets a split
// edge of its neighbour, as where an extrusion's cap meets its finer side walls) leaves the two
// faces unconnected. Splits each such edge at the vertices on it, fanning the triangle from its
// opposite corner, until none is left.
void split_t_junctions(Mesh& m, float tolerance) {
  const float tol2 = tolerance * tolerance;
  for (int pass = 0;; ++pass) {
    if (pass > 32) throw Error("resample: T-junction repair did not converge");
    // Only an edge that one triangle alone uses can have a vertex of another face on it, and
    // only a vertex of such an edge can be that vertex.
    std::unordered_map<uint64_t, int> uses;
    for (const auto& t : m.triangles)
      for (int i = 0; i < 3; ++i)
        ++uses[edge_key(t[i], t[(i + 1) % 3])];
    const float cell = tolerance * 1000;
    PointGrid grid(cell);
    std::vector<bool> on_boundary(m.positions.size(), false);
    for (const auto& [k, n] : uses) {
      if (n != 1) continue;
      for (uint32_t v : {static_cast<uint32_t>(k >> 32), static_cast<uint32_t>(k & 0xFFFFFFFFu)}) {
        if (on_boundary[v]) continue;
        on_boundary[v] = true;
        grid.insert(m.positions[v], v);
      }
    }
    bool changed = false;
    std::vector<std::array<uint32_t, 3>> next;
    next.reserve(m.triangles.size());
    for (const auto& t : m.triangles) {
      bool split = false;
      for (int i = 0; i < 3 && !split; ++i) {
        const uint32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
        if (uses[edge_key(a, b)] != 1) continue;
        const Eigen::Vector3f pa = m.positions[a], ab = m.positions[b] - pa;
        const float len2 = ab.squaredNorm();
        if (!(len2 > 0)) continue;
        // The vertices within `tolerance` of the segment's interior, by position along it.
        std::vector<std::pair<float, uint32_t>> on;
        const int steps = static_cast<int>(std::ceil(std::sqrt(len2) / cell)) + 1;
        for (int k = 0; k <= steps; ++k) {
          grid.for_near(pa + ab * (static_cast<float>(k) / steps), [&](uint32_t v) {
            if (v == a || v == b || v == c) return;
            const Eigen::Vector3f d = m.positions[v] - pa;
            const float s = d.dot(ab) / len2;
            if (s <= 1e-4f || s >= 1 - 1e-4f) return;
            if ((d - s * ab).squaredNorm() < tol2) on.emplace_back(s, v);
          });
        }
        if (on.empty()) continue;
        std::sort(on.begin(), on.end());
        on.erase(std::unique(on.begin(), on.end(),
                             [](const auto& x, const auto& y) { return x.second == y.second; }),
                 on.end());
        uint32_t prev = a;
        for (const auto& [s, v] : on) {
          next.push_back({prev, v, c});
          prev = v;
        }
        next.push_back({prev, b, c});
        split = changed = true;
      }
      if (!split) next.push_back(t);
    }
    m.triangles = std::move(next);
    if (!changed) return;
  }
}

}  // namespace

Mesh weld_vertices(const Mesh& in, float tolerance) {
  if (!(tolerance > 0)) throw std::invalid_argument("weld_vertices: tolerance must be > 0");
  const bool normals = !in.positions.empty() && in.normals.size() == in.positions.size();
  const bool colors = has_colors(in);
  Mesh out;
  PointGrid grid(tolerance);
  const float tol2 = tolerance * tolerance;
  std::vector<uint32_t> remap(in.positions.size());
  for (size_t i = 0; i < in.positions.size(); ++i) {
    const Eigen::Vector3f& p = in.positions[i];
    uint32_t found = kNone;
    grid.for_near(p, [&](uint32_t j) {
      if (found == kNone && (out.positions[j] - p).squaredNorm() < tol2) found = j;
    });
    if (found == kNone) {
      found = static_cast<uint32_t>(out.positions.size());
      out.positions.push_back(p);
      if (normals) out.normals.push_back(in.normals[i]);
      if (colors) out.colors.push_back(in.colors[i]);
      grid.insert(p, found);
    }
    remap[i] = found;
  }
  std::unordered_set<std::array<uint32_t, 3>, TriangleHash> seen;
  for (const auto& t : in.triangles) {
    for (uint32_t v : t)
      if (v >= remap.size()) throw std::invalid_argument("weld_vertices: bad vertex index");
    const std::array<uint32_t, 3> r = {remap[t[0]], remap[t[1]], remap[t[2]]};
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;
    const Eigen::Vector3f& a = out.positions[r[0]];
    if ((out.positions[r[1]] - a).cross(out.positions[r[2]] - a).squaredNorm() == 0) continue;
    if (!seen.insert(sorted(r)).second) continue;
    out.triangles.push_back(r);
  }
  return out;
}

Mesh resample_evenly(const Mesh& input, float spacing) {
  if (!(spacing > 0) || !std::isfinite(spacing)) {
    throw std::invalid_argument("resample_evenly: spacing must be a positive number");
  }
  if (input.triangles.empty())
    throw std::invalid_argument("resample_evenly: the mesh has no faces");
  double area = 0;
  for (const auto& t : input.triangles) {
    for (uint32_t v : t)
      if (v >= input.positions.size()) throw std::invalid_argument("resample_evenly: bad index");
    const Eigen::Vector3f& a = input.positions[t[0]];
    area += 0.5 * (input.positions[t[1]] - a).cross(input.positions[t[2]] - a).norm();
  }
  const double h = spacing / 2.0;
  // A refined triangle has edges near h: about area / (0.4 h^2) vertices.
  if (area / (0.4 * h * h) > static_cast<double>(kMaxRefinedVertices)) {
    throw std::invalid_argument("resample_evenly: spacing " + std::to_string(spacing) +
                                " is too small for a surface of area " + std::to_string(area));
  }
  Mesh m = weld_vertices(input, spacing * 1e-3f);
  split_t_junctions(m, spacing * 1e-3f);
  m.normals.clear();
  refine(m, static_cast<float>(h));
  compute_vertex_normals(m);
  const size_t n = m.positions.size();

  // Connected parts and the edge graph (CSR, both directions; an edge shared by two triangles
  // is listed twice, which costs Dijkstra nothing).
  UnionFind parts(n);
  std::vector<bool> used(n, false);
  std::vector<uint32_t> first(n + 1, 0);
  for (const auto& t : m.triangles) {
    for (int i = 0; i < 3; ++i) {
      used[t[i]] = true;
      parts.unite(t[i], t[(i + 1) % 3]);
      first[t[i] + 1] += 2;
    }
  }
  for (size_t i = 0; i < n; ++i)
    first[i + 1] += first[i];
  std::vector<uint32_t> neighbours(first[n]);
  {
    std::vector<uint32_t> fill(first.begin(), first.end() - 1);
    for (const auto& t : m.triangles) {
      for (int i = 0; i < 3; ++i) {
        const uint32_t a = t[i], b = t[(i + 1) % 3];
        neighbours[fill[a]++] = b;
        neighbours[fill[b]++] = a;
      }
    }
  }

  // Greedy Poisson-disk seeds.
  PointGrid grid(spacing);
  const float s2 = spacing * spacing;
  std::vector<uint32_t> seeds;
  for (uint32_t v = 0; v < n; ++v) {
    if (!used[v]) continue;  // not on the surface
    const Eigen::Vector3f& p = m.positions[v];
    const uint32_t part = parts.find(v);
    bool blocked = false;
    grid.for_near(p, [&](uint32_t s) {
      blocked = blocked || ((m.positions[s] - p).squaredNorm() < s2 &&
                            m.normals[s].dot(m.normals[v]) > -0.5f && parts.find(s) == part);
    });
    if (blocked) continue;
    grid.insert(p, v);
    seeds.push_back(v);
  }

  // Clusters: the nearest seed along the surface.
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<uint32_t> region(n, kNone);
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (uint32_t k = 0; k < seeds.size(); ++k) {
    dist[seeds[k]] = 0;
    region[seeds[k]] = k;
    queue.emplace(0.0, seeds[k]);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (uint32_t e = first[v]; e < first[v + 1]; ++e) {
      const uint32_t w = neighbours[e];
      const double dw = d + (m.positions[v] - m.positions[w]).cast<double>().norm();
      if (dw < dist[w]) {
        dist[w] = dw;
        region[w] = region[v];
        queue.emplace(dw, w);
      }
    }
  }

  Mesh out;
  const bool colors = has_colors(m);
  for (uint32_t s : seeds) {
    out.positions.push_back(m.positions[s]);
    if (colors) out.colors.push_back(m.colors[s]);
  }
  std::unordered_set<std::array<uint32_t, 3>, TriangleHash> seen;
  for (const auto& t : m.triangles) {
    const std::array<uint32_t, 3> r = {region[t[0]], region[t[1]], region[t[2]]};
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;
    if (!seen.insert(sorted(r)).second) continue;
    out.triangles.push_back(r);
  }
  compute_vertex_normals(out);
  return out;
}

}  // namespace pvn3d
