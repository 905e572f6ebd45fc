// PLY and OFF reading and writing, on files written by hand, and mesh measurements.
#include <gtest/gtest.h>

#include <fstream>

#include "host/mesh/mesh.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string error_of(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

const char* kAsciiPly =
    "ply\r\n"
    "format ascii 1.0\n"
    "comment a quad and a triangle\n"
    "element vertex 5\n"
    "property float x\nproperty float y\nproperty float z\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property float confidence\n"
    "element face 2\n"
    "property list uchar int vertex_indices\n"
    "element edge 1\n"
    "property int vertex1\nproperty int vertex2\n"
    "end_header\n"
    "0 0 0 255 0 0 1\n1 0 0 0 255 0 1\n1 1 0 0 0 255 1\n0 1 0 9 8 7 1\n0.5 0.5 2 1 2 3 0.5\n"
    "4 0 1 2 3\n3 0 1 4\n"
    "0 1\n";

TEST(MeshIo, ReadsAsciiPlyWithColoursExtraPropertiesAndQuads) {
  test::TempDir dir;
  write_text(dir.file("a.ply"), kAsciiPly);
  const Mesh m = read_mesh(dir.file("a.ply"));
  ASSERT_EQ(m.positions.size(), 5u);
  EXPECT_EQ(m.positions[4], Eigen::Vector3f(0.5f, 0.5f, 2.f));
  ASSERT_EQ(m.colors.size(), 5u);
  EXPECT_EQ(m.colors[3], (std::array<uint8_t, 3>{9, 8, 7}));
  EXPECT_TRUE(m.normals.empty());
  // The quad becomes the fan (0 1 2), (0 2 3).
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[0], (std::array<uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<uint32_t, 3>{0, 1, 4}));
}

TEST(MeshIo, BinaryRoundTrip) {
  test::TempDir dir;
  Mesh m;
  m.positions = {{0, 0, 0}, {10.5f, 0, 0}, {0, -3.25f, 1e-3f}};
  m.normals = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}};
  m.colors = {{{1, 2, 3}}, {{250, 251, 252}}, {{0, 128, 255}}};
  m.triangles = {{0, 1, 2}};
  write_ply(dir.file("b.ply"), m, {"test"});
  const Mesh r = read_mesh(dir.file("b.ply"));
  EXPECT_EQ(r.positions, m.positions);
  EXPECT_EQ(r.normals, m.normals);
  EXPECT_EQ(r.colors, m.colors);
  EXPECT_EQ(r.triangles, m.triangles);
}

TEST(MeshIo, TruncatedBinaryPlyNamesFileAndElement) {
  test::TempDir dir;
  Mesh m;
  for (int i = 0; i < 100; ++i)
    m.positions.emplace_back(static_cast<float>(i), 0.f, 0.f);
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  write_ply(dir.file("t.ply"), m, {});
  std::ifstream in(dir.file("t.ply"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  write_text(dir.file("t.ply"), bytes.substr(0, bytes.size() - 5));  // into the last face
  std::string e = error_of(dir.file("t.ply"));
  EXPECT_NE(e.find("t.ply: face 1 of 2"), std::string::npos) << e;
  EXPECT_NE(e.find("unexpected end of file"), std::string::npos) << e;
  // Cut into the vertices: refused before reading, naming the count.
  write_text(dir.file("t.ply"), bytes.substr(0, bytes.size() - 800));
  e = error_of(dir.file("t.ply"));
  EXPECT_NE(e.find("announces 100 vertices"), std::string::npos) << e;
}

TEST(MeshIo, MalformedPlyIsRefused) {
  test::TempDir dir;
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  write_text(dir.file("idx.ply"), head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_NE(error_of(dir.file("idx.ply")).find("face 0 uses vertex 7 but there are only 3"),
            std::string::npos)
      << error_of(dir.file("idx.ply"));
  write_text(dir.file("num.ply"), head + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(error_of(dir.file("num.ply")).find("vertex 1 of 3, property 'y': expected a number"),
            std::string::npos)
      << error_of(dir.file("num.ply"));
  write_text(dir.file("two.ply"), head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
  EXPECT_NE(error_of(dir.file("two.ply")).find("at least 3 vertices"), std::string::npos);
  write_text(dir.file("noxyz.ply"),
             "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n");
  EXPECT_NE(error_of(dir.file("noxyz.ply")).find("lacks x, y or z"), std::string::npos);
  write_text(dir.file("magic.ply"), "PLY\n");
  EXPECT_NE(error_of(dir.file("magic.ply")).find("not a PLY file"), std::string::npos);
  write_text(dir.file("hdr.ply"), "ply\nformat ascii 1.0\nelement vertex 1\n");
  EXPECT_NE(error_of(dir.file("hdr.ply")).find("no end_header"), std::string::npos);
  EXPECT_NE(error_of(dir.file("missing.ply")).find("cannot open"), std::string::npos);
  EXPECT_NE(error_of(dir.file("x.obj")).find("unknown mesh format"), std::string::npos);
}

TEST(MeshIo, ReadsOffWithCommentsAndPolygons) {
  test::TempDir dir;
  write_text(dir.file("q.off"),
             "OFF\n# a square and a triangle\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
             "0 0 1 # apex\n4 0 1 2 3\n3 0 1 4 0.5 0.5 0.5\n");
  const Mesh m = read_mesh(dir.file("q.off"));
  ASSERT_EQ(m.positions.size(), 5u);
  EXPECT_EQ(m.positions[4], Eigen::Vector3f(0, 0, 1));
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[1], (std::array<uint32_t, 3>{0, 2, 3}));
  write_text(dir.file("bad.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  EXPECT_NE(error_of(dir.file("bad.off")).find("bad.off: line 6: face 0: vertex index 2"),
            std::string::npos)
      << error_of(dir.file("bad.off"));
  write_text(dir.file("short.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  EXPECT_NE(error_of(dir.file("short.off")).find("unexpected end of file, expected vertex 2"),
            std::string::npos)
      << error_of(dir.file("short.off"));
}

TEST(MeshMeasures, BoundsDiameterNormals) {
  // A unit cube's 8 corners: diameter = sqrt(3); one triangle in z = 0 facing +z.
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  m.triangles = {{0, 1, 3}};
  EXPECT_NEAR(mesh_diameter(m), std::sqrt(3.0), 1e-12);
  const Bounds b = mesh_bounds(m);
  EXPECT_EQ(b.center(), Eigen::Vector3d(0.5, 0.5, 0.5));
  compute_vertex_normals(m);
  EXPECT_EQ(m.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(m.normals[7], Eigen::Vector3f(0, 0, 0));  // in no triangle
}

TEST(MeshMeasures, DiameterMatchesBruteForce) {
  Mesh m;
  uint32_t s = 1;
  auto next = [&]() { return (s = s * 1664525u + 1013904223u) / 4294967296.0f - 0.5f; };
  for (int i = 0; i < 2000; ++i)
    m.positions.emplace_back(next(), 0.3f * next(), 2.f * next());
  double best = 0;
  for (const auto& a : m.positions)
    for (const auto& b : m.positions)
      best = std::max(best, (a.cast<double>() - b.cast<double>()).norm());
  EXPECT_DOUBLE_EQ(mesh_diameter(m), best);
}

}  // namespace
}  // namespace pvn3d
