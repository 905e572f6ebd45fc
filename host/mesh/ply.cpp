// PLY reading and writing (http://paulbourke.net/dataformats/ply/ describes the format).
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "host/io/file_error.h"
#include "host/mesh/mesh.h"

namespace pvn3d {

namespace {

enum class Format { kAscii, kBinaryLe, kBinaryBe };
enum class Scalar { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

struct Property {
  std::string name;
  Scalar type = Scalar::kF32;
  bool is_list = false;
  Scalar count_type = Scalar::kU8;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
};

size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::kI8:
    case Scalar::kU8:
      return 1;
    case Scalar::kI16:
    case Scalar::kU16:
      return 2;
    case Scalar::kI32:
    case Scalar::kU32:
    case Scalar::kF32:
      return 4;
    case Scalar::kF64:
      return 8;
  }
  return 0;
}

bool parse_scalar(const std::string& s, Scalar& out) {
  static const std::pair<const char*, Scalar> names[] = {
      {"char", Scalar::kI8},     {"int8", Scalar::kI8},     {"uchar", Scalar::kU8},
      {"uint8", Scalar::kU8},    {"short", Scalar::kI16},   {"int16", Scalar::kI16},
      {"ushort", Scalar::kU16},  {"uint16", Scalar::kU16},  {"int", Scalar::kI32},
      {"int32", Scalar::kI32},   {"uint", Scalar::kU32},    {"uint32", Scalar::kU32},
      {"float", Scalar::kF32},   {"float32", Scalar::kF32}, {"double", Scalar::kF64},
      {"float64", Scalar::kF64},
  };
  for (const auto& [n, t] : names) {
    if (s == n) {
      out = t;
      return true;
    }
  }
  return false;
}

// Reads values of the body one at a time, in either encoding, with the position for errors.
class BodyReader {
 public:
  BodyReader(const std::string& path, Format format, std::string body)
      : path_(path), format_(format), body_(std::move(body)) {}

  void set_context(const std::string& element, size_t index, size_t count) {
    element_ = &element;
    index_ = index;
    count_ = count;
  }

  double read(Scalar type, const std::string& property) {
    if (format_ == Format::kAscii) return read_ascii(property);
    const size_t n = scalar_size(type);
    if (pos_ + n > body_.size()) fail(property, "unexpected end of file");
    uint8_t b[8];
    std::memcpy(b, body_.data() + pos_, n);
    pos_ += n;
    const bool swap =
        (format_ == Format::kBinaryLe) != (std::endian::native == std::endian::little);
    if (swap) {
      for (size_t i = 0; i < n / 2; ++i)
        std::swap(b[i], b[n - 1 - i]);
    }
    switch (type) {
      case Scalar::kI8:
        return static_cast<int8_t>(b[0]);
      case Scalar::kU8:
        return b[0];
      case Scalar::kI16:
        return as<int16_t>(b);
      case Scalar::kU16:
        return as<uint16_t>(b);
      case Scalar::kI32:
        return as<int32_t>(b);
      case Scalar::kU32:
        return as<uint32_t>(b);
      case Scalar::kF32:
        return as<float>(b);
      case Scalar::kF64:
        return as<double>(b);
    }
    return 0;
  }

  // Bytes left for binary bodies: lets a header that announces more data than the file holds be
  // refused before allocating for it.
  size_t remaining() const { return body_.size() - pos_; }

  [[noreturn]] void fail(const std::string& property, const std::string& what) const {
    throw FileError(path_, *element_ + " " + std::to_string(index_) + " of " +
                               std::to_string(count_) + ", property '" + property + "': " + what);
  }

 private:
  template <typename T>
  static double as(const uint8_t* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return static_cast<double>(v);
  }

  double read_ascii(const std::string& property) {
    while (pos_ < body_.size() && std::isspace(static_cast<unsigned char>(body_[pos_])))
      ++pos_;
    if (pos_ >= body_.size()) fail(property, "unexpected end of file");
    const char* start = body_.c_str() + pos_;
    char* end = nullptr;
    const double v = std::strtod(start, &end);
    if (end == start) fail(property, "expected a number");
    pos_ += static_cast<size_t>(end - start);
    return v;
  }

  std::string path_;
  Format format_;
  std::string body_;
  size_t pos_ = 0;
  const std::string* element_ = nullptr;
  size_t index_ = 0, count_ = 0;
};

std::vector<Element> parse_header(const std::string& path, std::istream& in, Format& format) {
  std::string line;
  auto next = [&]() {
    if (!std::getline(in, line)) throw FileError(path, "PLY header has no end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  next();
  if (line != "ply") throw FileError(path, "not a PLY file (no 'ply' magic line)");
  std::vector<Element> elements;
  bool have_format = false;
  for (;;) {
    next();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "end_header") break;
    if (word == "format") {
      std::string f, version;
      ls >> f >> version;
      if (f == "ascii") {
        format = Format::kAscii;
      } else if (f == "binary_little_endian") {
        format = Format::kBinaryLe;
      } else if (f == "binary_big_endian") {
        format = Format::kBinaryBe;
      } else {
        throw FileError(path, "unknown PLY format '" + f + "'");
      }
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (e.name.empty() || !ls || count < 0) {
        throw FileError(path, "malformed PLY header line '" + line + "'");
      }
      e.count = static_cast<size_t>(count);
      elements.push_back(std::move(e));
    } else if (word == "property") {
      if (elements.empty()) {
        throw FileError(path, "PLY property before any element: '" + line + "'");
      }
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        if (!parse_scalar(ct, p.count_type) || !parse_scalar(it, p.type) || p.name.empty()) {
          throw FileError(path, "malformed PLY property line '" + line + "'");
        }
      } else {
        ls >> p.name;
        if (!parse_scalar(t, p.type) || p.name.empty()) {
          throw FileError(path, "malformed PLY property line '" + line + "'");
        }
      }
      elements.back().properties.push_back(p);
    } else {
      throw FileError(path, "unknown PLY header keyword '" + word + "'");
    }
  }
  if (!have_format) throw FileError(path, "PLY header has no format line");
  return elements;
}

int find_property(const Element& e, const std::initializer_list<const char*> names) {
  for (size_t i = 0; i < e.properties.size(); ++i)
    for (const char* n : names)
      if (e.properties[i].name == n && !e.properties[i].is_list) return static_cast<int>(i);
  return -1;
}

void read_vertices(BodyReader& body, const Element& e, Mesh& mesh, Format format,
                   const std::string& path) {
  const int ix = find_property(e, {"x"}), iy = find_property(e, {"y"}),
            iz = find_property(e, {"z"});
  if (ix < 0 || iy < 0 || iz < 0) {
    throw FileError(path, "PLY element 'vertex' lacks x, y or z");
  }
  const int inx = find_property(e, {"nx"}), iny = find_property(e, {"ny"}),
            inz = find_property(e, {"nz"});
  const int ir = find_property(e, {"red", "diffuse_red"}),
            ig = find_property(e, {"green", "diffuse_green"}),
            ib = find_property(e, {"blue", "diffuse_blue"});
  const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
  const bool colors = ir >= 0 && ig >= 0 && ib >= 0;
  // The fewest bytes a vertex can take (an ascii value is at least a digit and a separator).
  size_t row = 0;
  for (const auto& p : e.properties)
    row += format == Format::kAscii ? 2 : scalar_size(p.is_list ? p.count_type : p.type);
  {
    if (row > 0 && e.count > body.remaining() / row) {
      throw FileError(path, "header announces " + std::to_string(e.count) +
                                " vertices, more than the file holds (truncated?)");
    }
  }
  mesh.positions.resize(e.count);
  if (normals) mesh.normals.resize(e.count);
  if (colors) mesh.colors.resize(e.count);
  std::vector<double> v(e.properties.size());
  for (size_t i = 0; i < e.count; ++i) {
    body.set_context(e.name, i, e.count);
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (p.is_list) {
        const double n = body.read(p.count_type, p.name);
        if (n < 0 || n != std::floor(n)) body.fail(p.name, "bad list length");
        for (long long j = 0; j < static_cast<long long>(n); ++j)
          body.read(p.type, p.name);
        continue;
      }
      v[k] = body.read(p.type, p.name);
    }
    for (int k : {ix, iy, iz, inx, iny, inz}) {
      if (k >= 0 && !std::isfinite(v[k])) body.fail(e.properties[k].name, "not a finite number");
    }
    mesh.positions[i] = Eigen::Vector3f(v[ix], v[iy], v[iz]);
    if (normals) mesh.normals[i] = Eigen::Vector3f(v[inx], v[iny], v[inz]);
    if (colors) {
      const bool unit =
          e.properties[ir].type == Scalar::kF32 || e.properties[ir].type == Scalar::kF64;
      for (int c = 0; c < 3; ++c) {
        double x = v[c == 0 ? ir : c == 1 ? ig : ib];
        if (unit) x *= 255.0;  // float colours are 0..1
        mesh.colors[i][c] = static_cast<uint8_t>(std::clamp(std::lround(x), 0L, 255L));
      }
    }
  }
}

void read_faces(BodyReader& body, const Element& e, Mesh& mesh) {
  int list = -1;
  for (size_t k = 0; k < e.properties.size(); ++k) {
    const auto& p = e.properties[k];
    if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) list = k;
  }
  if (list < 0) {
    throw Error("PLY element 'face' has no list property vertex_indices");
  }
  std::vector<uint32_t> poly;
  for (size_t i = 0; i < e.count; ++i) {
    body.set_context(e.name, i, e.count);
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (!p.is_list) {
        body.read(p.type, p.name);
        continue;
      }
      const double n = body.read(p.count_type, p.name);
      if (n < 0 || n != std::floor(n) || n > 1e6) body.fail(p.name, "bad list length");
      const size_t count = static_cast<size_t>(n);
      if (static_cast<int>(k) != list) {
        for (size_t j = 0; j < count; ++j)
          body.read(p.type, p.name);
        continue;
      }
      if (count < 3)
        body.fail(p.name, "a face needs at least 3 vertices, got " + std::to_string(count));
      poly.resize(count);
      for (size_t j = 0; j < count; ++j) {
        const double idx = body.read(p.type, p.name);
        if (idx < 0 || idx != std::floor(idx) || idx >= 4294967295.0) {
          body.fail(p.name, "bad vertex index " + std::to_string(idx));
        }
        poly[j] = static_cast<uint32_t>(idx);
      }
      for (size_t j = 1; j + 1 < count; ++j)  // a fan: polygons in PLY files are convex
        mesh.triangles.push_back({poly[0], poly[j], poly[j + 1]});
    }
  }
}

}  // namespace

Mesh read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open");
  Format format = Format::kAscii;
  const std::vector<Element> elements = parse_header(path, in, format);
  std::string body{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  BodyReader reader(path, format, std::move(body));
  Mesh mesh;
  bool have_vertices = false;
  for (const Element& e : elements) {
    if (e.name == "vertex") {
      read_vertices(reader, e, mesh, format, path);
      have_vertices = true;
    } else if (e.name == "face") {
      try {
        read_faces(reader, e, mesh);
      } catch (const FileError&) {
        throw;
      } catch (const Error& err) {
        throw FileError(path, err.what());
      }
    } else {
      // Another element (edges, materials): read past it value by value.
      for (size_t i = 0; i < e.count; ++i) {
        reader.set_context(e.name, i, e.count);
        for (const Property& p : e.properties) {
          const double n = p.is_list ? reader.read(p.count_type, p.name) : 1;
          if (n < 0 || n != std::floor(n) || n > 1e6) reader.fail(p.name, "bad list length");
          for (long long j = 0; j < static_cast<long long>(n); ++j)
            reader.read(p.type, p.name);
        }
      }
    }
  }
  if (!have_vertices) throw FileError(path, "PLY file has no 'vertex' element");
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (uint32_t v : mesh.triangles[i]) {
      if (v >= mesh.positions.size()) {
        throw FileError(path, "face " + std::to_string(i) + " uses vertex " + std::to_string(v) +
                                  " but there are only " + std::to_string(mesh.positions.size()));
      }
    }
  }
  return mesh;
}

void write_ply(const std::string& path, const Mesh& mesh,
               const std::vector<std::string>& comments) {
  const bool normals = !mesh.normals.empty();
  const bool colors = !mesh.colors.empty();
  if ((normals && mesh.normals.size() != mesh.positions.size()) ||
      (colors && mesh.colors.size() != mesh.positions.size())) {
    throw std::invalid_argument(path + ": normals or colours do not match the vertex count");
  }
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : comments)
    h << "comment " << c << "\n";
  h << "element vertex " << mesh.positions.size() << "\n"
    << "property float x\nproperty float y\nproperty float z\n";
  if (normals) h << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  h << "element face " << mesh.triangles.size() << "\n"
    << "property list uchar int vertex_indices\nend_header\n";
  std::string out = h.str();
  auto put_f32 = [&](float f) {
    uint32_t u = std::bit_cast<uint32_t>(f);
    for (int b = 0; b < 4; ++b)
      out.push_back(static_cast<char>((u >> (8 * b)) & 0xFF));
  };
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      put_f32(mesh.positions[i][k]);
    if (normals)
      for (int k = 0; k < 3; ++k)
        put_f32(mesh.normals[i][k]);
    if (colors)
      for (int k = 0; k < 3; ++k)
        out.push_back(static_cast<char>(mesh.colors[i][k]));
  }
  for (const auto& t : mesh.triangles) {
    out.push_back(3);
    for (uint32_t v : t)
      for (int b = 0; b < 4; ++b)
        out.push_back(static_cast<char>((v >> (8 * b)) & 0xFF));
  }
  std::ofstream f(path, std::ios::binary);
  if (!f) throw FileError(path, "cannot create");
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (!f.flush()) throw FileError(path, "write failed");
}

}  // namespace pvn3d
