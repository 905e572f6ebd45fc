// OFF reading (the format of CGAL's sample meshes): "OFF", then "nv nf ne", nv lines "x y z",
// nf lines "n i0 ... i(n-1)" with optional trailing colour values; '#' starts a comment.
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/io/file_error.h"
#include "host/mesh/mesh.h"

namespace pvn3d {

namespace {

class OffLines {
 public:
  explicit OffLines(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw FileError(path, "cannot open");
  }
  // The next line with content (comments and blank lines skipped), as a stream of tokens.
  std::istringstream next(const std::string& what) {
    std::string line;
    while (std::getline(in_, line)) {
      ++number_;
      const size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r") != std::string::npos) return std::istringstream(line);
    }
    fail("unexpected end of file, expected " + what);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(path_, "line " + std::to_string(number_) + ": " + what);
  }

 private:
  std::string path_;
  std::ifstream in_;
  size_t number_ = 0;
};

}  // namespace

Mesh read_off(const std::string& path) {
  OffLines lines(path);
  std::istringstream first = lines.next("the OFF header");
  std::string magic;
  first >> magic;
  if (magic != "OFF") lines.fail("expected 'OFF', got '" + magic + "' (only plain OFF is read)");
  long long nv = -1, nf = -1, ne = 0;
  if (!(first >> nv)) {
    std::istringstream counts = lines.next("the vertex and face counts");
    counts >> nv >> nf >> ne;
  } else {
    first >> nf >> ne;
  }
  if (nv < 0 || nf < 0 || nv > 100'000'000 || nf > 100'000'000) {
    lines.fail("bad vertex or face count");
  }
  Mesh mesh;
  mesh.positions.resize(static_cast<size_t>(nv));
  for (long long i = 0; i < nv; ++i) {
    std::istringstream ls = lines.next("vertex " + std::to_string(i));
    double x, y, z;
    if (!(ls >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      lines.fail("vertex " + std::to_string(i) + ": expected three finite numbers");
    }
    mesh.positions[i] = Eigen::Vector3f(x, y, z);
  }
  std::vector<uint32_t> poly;
  for (long long i = 0; i < nf; ++i) {
    std::istringstream ls = lines.next("face " + std::to_string(i));
    long long n = 0;
    if (!(ls >> n) || n < 3 || n > 1'000'000) {
      lines.fail("face " + std::to_string(i) + ": expected a vertex count of at least 3");
    }
    poly.resize(static_cast<size_t>(n));
    for (long long j = 0; j < n; ++j) {
      long long v = -1;
      if (!(ls >> v) || v < 0 || v >= nv) {
        lines.fail("face " + std::to_string(i) + ": vertex index " + std::to_string(j) +
                   " missing or outside [0, " + std::to_string(nv) + ")");
      }
      poly[j] = static_cast<uint32_t>(v);
    }
    for (size_t j = 1; j + 1 < poly.size(); ++j)
      mesh.triangles.push_back({poly[0], poly[j], poly[j + 1]});
  }
  return mesh;
}

}  // namespace pvn3d
