#include "host/synth/objects.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "host/io/file_error.h"
#include "host/synth/shapes.h"

namespace pvn3d::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kSpacing = 0.006f;  // metres between vertices of the procedural meshes

Eigen::Matrix3d rot_x(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_y(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

Eigen::Vector3f rgb(int r, int g, int b) {
  return Eigen::Vector3f(r, g, b) / 255.f;
}

// Moves the origin to the bbox centre (BOP's model frame) and bakes the texture into the
// vertex colours.
void finish(SynthObject& o) {
  const Eigen::Vector3f c = mesh_bounds(o.mesh).center().cast<float>();
  for (auto& p : o.mesh.positions)
    p -= c;
  o.mesh.colors.resize(o.mesh.positions.size());
  for (size_t i = 0; i < o.mesh.positions.size(); ++i) {
    const Eigen::Vector3f a = albedo(o.texture, o.mesh.positions[i]) * 255.f;
    for (int k = 0; k < 3; ++k)
      o.mesh.colors[i][k] = static_cast<uint8_t>(std::lround(a[k]));
  }
}

// Each of the six axis directions down, the first (z up) weighted `upright`.
std::vector<RestPose> axis_rest_poses(double upright) {
  const double rest = (1 - upright) / 5;
  return {{Eigen::Matrix3d::Identity(), upright, false},
          {rot_x(180), rest, false},
          {rot_x(90), rest, false},
          {rot_x(-90), rest, false},
          {rot_y(90), rest, false},
          {rot_y(-90), rest, false}};
}

SynthObject make_clamp(float scale) {
  SynthObject o;
  // A C-shaped profile in the x-z plane: a long lower arm, a shorter upper arm, extruded 22 mm.
  const float L = 0.16f, J = 0.08f, t = 0.018f;
  std::vector<Eigen::Vector2f> profile = {
      {0, 0}, {L, 0}, {L, t}, {t, t}, {t, J - t}, {0.6f * L, J - t}, {0.6f * L, J}, {0, J}};
  for (auto& p : profile)
    p *= scale;
  o.mesh = make_extrusion(profile, 0.022f * scale, kSpacing * scale);
  o.texture = {Pattern::kStripes,
               rgb(235, 120, 20),
               rgb(30, 30, 30),
               0.02f,
               Eigen::Vector3f::UnitX(),
               0.1f,
               scale,
               5};
  o.rest_poses = {
      {rot_x(90), 0.4, false}, {rot_x(-90), 0.4, false}, {Eigen::Matrix3d::Identity(), 0.2, false}};
  return o;
}

}  // namespace

std::vector<std::string> procedural_object_names() {
  return {"box", "can", "mug", "clamp", "clamp_xl"};
}

SynthObject make_procedural_object(const std::string& name) {
  SynthObject o;
  if (name == "box") {
    o.mesh = make_box({0.10f, 0.06f, 0.15f}, kSpacing);
    o.texture = {Pattern::kCheckers,
                 rgb(200, 40, 40),
                 rgb(240, 225, 200),
                 0.025f,
                 Eigen::Vector3f::UnitZ(),
                 0.15f,
                 1.f,
                 1};
    o.rest_poses = axis_rest_poses(0.4);
  } else if (name == "can") {
    const float R = 0.034f, H = 0.10f;
    o.mesh = make_lathe({{0, 0}, {R, 0}, {R, H}, {0, H}}, 48, kSpacing);
    // Rings only, no speckle: the can is exactly symmetric about z, texture included.
    o.texture = {Pattern::kStripes,
                 rgb(30, 70, 200),
                 rgb(245, 210, 40),
                 0.025f,
                 Eigen::Vector3f::UnitZ(),
                 0.f,
                 1.f,
                 2};
    o.symmetric_z = true;
    // The 180-degree turn about x maps (x, y, z) to (x, -y, -z): the lathe's angles 2 pi j / 48
    // onto themselves and the rings about z = 0 onto each other, and the ring stripes are
    // centred on z = 0 (colour a on |z| < period / 4, then alternating), so texture and shape
    // are unchanged. With the continuous symmetry about z it also gives the turn about y.
    Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
    flip(1, 1) = flip(2, 2) = -1;  // exactly, not cos(pi)
    o.symmetries_discrete = {flip};
    o.rest_poses = {{Eigen::Matrix3d::Identity(), 0.5, false},
                    {rot_x(180), 0.1, false},
                    {rot_x(90), 0.4, true}};
  } else if (name == "mug") {
    const float R = 0.04f, H = 0.09f, w = 0.005f, b = 0.006f;
    o.mesh = make_lathe({{0, 0}, {R, 0}, {R, H}, {R - w, H}, {R - w, b}, {0, b}}, 48, kSpacing);
    // The handle: a half circle in the x-z plane whose ends sit inside the wall.
    std::vector<Eigen::Vector3f> path;
    const float x0 = R - w / 2, Rh = 0.028f;
    for (int k = 0; k <= 16; ++k) {
      const float phi = -1.5707963f + 3.1415926f * static_cast<float>(k) / 16;
      path.emplace_back(x0 + Rh * std::cos(phi), 0.f, H / 2 + Rh * std::sin(phi));
    }
    append_mesh(o.mesh, make_tube(path, 0.006f, 16));
    o.texture = {Pattern::kNoise,
                 rgb(40, 160, 70),
                 rgb(10, 60, 30),
                 0.03f,
                 Eigen::Vector3f::UnitZ(),
                 0.1f,
                 1.f,
                 3};
    o.rest_poses = {{Eigen::Matrix3d::Identity(), 0.6, false},
                    {rot_x(180), 0.15, false},
                    {rot_y(-90), 0.25, false}};  // lying on its side, handle up
  } else if (name == "clamp") {
    o = make_clamp(1.0f);
  } else if (name == "clamp_xl") {
    o = make_clamp(1.3f);
  } else {
    throw Error("unknown object '" + name + "'");
  }
  o.name = name;
  o.source = "procedural";
  finish(o);
  return o;
}

MeshSpec parse_mesh_spec(const std::string& arg) {
  MeshSpec s;
  const size_t at = arg.rfind('@');
  s.path = at == std::string::npos ? arg : arg.substr(0, at);
  if (at != std::string::npos) {
    const std::string d = arg.substr(at + 1);
    char* end = nullptr;
    const double mm = std::strtod(d.c_str(), &end);
    if (d.empty() || *end != '\0' || !(mm > 0) || !std::isfinite(mm)) {
      throw Error("--mesh " + arg + ": expected PATH@DIAMETER_MM, a positive number");
    }
    s.diameter_m = mm / 1000.0;
  }
  s.name = std::filesystem::path(s.path).stem().string();
  if (s.name.empty()) throw Error("--mesh " + arg + ": no file name");
  return s;
}

SynthObject make_mesh_object(const MeshSpec& spec, int palette) {
  SynthObject o;
  o.name = spec.name;
  o.source = spec.path;
  o.mesh = read_mesh(spec.path);
  if (o.mesh.triangles.empty()) throw FileError(spec.path, "the mesh has no faces");
  const double d = mesh_diameter(o.mesh);
  if (!(d > 0)) throw FileError(spec.path, "the mesh has zero extent");
  const float s = static_cast<float>(spec.diameter_m / d);
  for (auto& p : o.mesh.positions)
    p *= s;
  o.mesh.colors.clear();
  compute_vertex_normals(o.mesh);
  static const Eigen::Vector3f palettes[][2] = {{{0.55f, 0.35f, 0.75f}, {0.25f, 0.10f, 0.35f}},
                                                {{0.20f, 0.75f, 0.80f}, {0.05f, 0.30f, 0.40f}},
                                                {{0.80f, 0.60f, 0.35f}, {0.40f, 0.25f, 0.10f}},
                                                {{0.85f, 0.45f, 0.60f}, {0.35f, 0.10f, 0.20f}}};
  const auto& pal = palettes[palette % 4];
  o.texture = {Pattern::kNoise,          pal[0], pal[1], 0.02f,
               Eigen::Vector3f::UnitZ(), 0.1f,   1.f,    static_cast<unsigned>(11 + palette)};
  o.rest_poses = axis_rest_poses(1.0 / 6);
  finish(o);
  return o;
}

namespace {
struct KnownMesh {
  const char* name;
  const char* path;
  const char* package;
  double diameter_m;
};
constexpr KnownMesh kKnown[] = {
    {"bunny", "/usr/share/doc/opencv-doc/examples/viz/data/bunny.ply", "opencv-doc", 0.16},
    {"parasaurolophus",
     "/usr/share/doc/opencv-doc/examples/surface_matching/data/parasaurolophus_6700.ply",
     "opencv-doc", 0.20},
};
}  // namespace

std::vector<MeshSpec> installed_meshes() {
  std::vector<MeshSpec> out;
  for (const auto& k : kKnown)
    if (std::filesystem::exists(k.path)) out.push_back({k.name, k.path, k.diameter_m});
  return out;
}

MeshSpec known_mesh(const std::string& name) {
  for (const auto& k : kKnown) {
    if (name != k.name) continue;
    if (!std::filesystem::exists(k.path)) {
      throw Error("object '" + name + "' needs " + k.path + ", which the Debian package " +
                  k.package + " ships (apt-get install " + k.package + ")");
    }
    return {k.name, k.path, k.diameter_m};
  }
  throw Error("unknown object '" + name + "'");
}

std::vector<SynthObject> resolve_objects(const std::string& list,
                                         const std::vector<MeshSpec>& extra) {
  std::vector<SynthObject> out;
  int palette = 0;
  auto add_mesh = [&](const MeshSpec& m) { out.push_back(make_mesh_object(m, palette++)); };
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name.empty()) continue;
    if (name == "default" || name == "all") {
      for (const auto& p : procedural_object_names())
        out.push_back(make_procedural_object(p));
      if (name == "all")
        for (const auto& m : installed_meshes())
          add_mesh(m);
      continue;
    }
    bool procedural = false;
    for (const auto& p : procedural_object_names())
      procedural |= p == name;
    if (procedural) {
      out.push_back(make_procedural_object(name));
    } else {
      add_mesh(known_mesh(name));
    }
  }
  for (const auto& m : extra)
    add_mesh(m);
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (out[i].name == out[j].name) {
        throw Error("object '" + out[i].name + "' is listed twice");
      }
  if (out.empty()) throw Error("no objects: the object list is empty");
  return out;
}

}  // namespace pvn3d::synth
