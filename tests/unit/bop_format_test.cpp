// What the BOP toolkit expects of a pvn3d synth dataset, each checked independently of the
// writer: models_eval, the test targets, the whole silhouette of truncated objects, BOP's boxes,
// the can's flip symmetry, and result-file names the toolkit's parser reads back.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "host/eval/bop19.h"
#include "host/eval/bop_dataset.h"
#include "host/eval/bop_names.h"
#include "host/io/json_fields.h"
#include "host/mesh/mesh.h"
#include "host/synth/frame_renderer.h"
#include "host/synth/objects.h"
#include "tests/support/mini_dataset.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

namespace fs = std::filesystem;

TEST(BopFormat, ModelsEvalHasNoRepeatedVertexAndTheSameModelsInfo) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const fs::path root = dir.path();
  EXPECT_EQ(read_json_file((root / "models" / "models_info.json").string()),
            read_json_file((root / "models_eval" / "models_info.json").string()));
  for (int id = 1; id <= 5; ++id) {
    const std::string file = "obj_" + bop::bop_id(id) + ".ply";
    const Mesh model = read_mesh((root / "models" / file).string());
    const Mesh eval = read_mesh((root / "models_eval" / file).string());
    ASSERT_FALSE(eval.triangles.empty()) << file;
    double closest = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < eval.positions.size(); ++i)
      for (size_t j = i + 1; j < eval.positions.size(); ++j)
        closest =
            std::min(closest, static_cast<double>((eval.positions[i] - eval.positions[j]).norm()));
    // Millimetres: no two vertices of models_eval closer than a fraction of its 3 mm spacing
    // (only the two sides of a wall thinner than that, the mug's 5 mm, may come closer).
    EXPECT_GT(closest, 0.5) << file;
    // The same object: the same extent.
    const Bounds a = mesh_bounds(model), b = mesh_bounds(eval);
    EXPECT_LT((a.min - b.min).norm(), 1.0) << file;
    EXPECT_LT((a.max - b.max).norm(), 1.0) << file;
  }
}

TEST(BopFormat, TestTargetsAreTheToolkitsEnumeration) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  // enumerate_test_targets.py: per image, objects with an instance at least 10 % visible, in the
  // order of their first such instance, with the count of such instances.
  nlohmann::json want = nlohmann::json::array(), images = nlohmann::json::array();
  for (const auto& s : d.scenes()) {
    for (const auto& f : s.frames) {
      images.push_back({{"im_id", f.im_id}, {"scene_id", f.scene_id}});
      std::vector<std::pair<int, int>> counts;
      for (size_t g = 0; g < f.gt.size(); ++g) {
        if (f.gt_info[g].visib_fract < 0.1) continue;
        auto it = std::find_if(counts.begin(), counts.end(),
                               [&](const auto& c) { return c.first == f.gt[g].obj_id; });
        if (it == counts.end())
          counts.emplace_back(f.gt[g].obj_id, 1);
        else
          ++it->second;
      }
      for (const auto& [obj, n] : counts)
        want.push_back(
            {{"im_id", f.im_id}, {"inst_count", n}, {"obj_id", obj}, {"scene_id", f.scene_id}});
    }
  }
  ASSERT_GT(want.size(), 3u);
  EXPECT_EQ(read_json_file((dir.path() / "test_targets_bop19.json").string()), want);
  EXPECT_EQ(read_json_file((dir.path() / "test_targets_bop24.json").string()), images);
}

// Sutherland-Hodgman clipping of a convex polygon to x in [x0, x1], y in [y0, y1], and its area.
double clipped_area(std::vector<Eigen::Vector2d> poly, double x0, double x1, double y0, double y1) {
  auto clip = [&](int axis, double limit, bool keep_below) {
    std::vector<Eigen::Vector2d> out;
    for (size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
      const bool ia = keep_below ? a[axis] <= limit : a[axis] >= limit;
      const bool ib = keep_below ? b[axis] <= limit : b[axis] >= limit;
      if (ia) out.push_back(a);
      if (ia != ib) out.push_back(a + (b - a) * ((limit - a[axis]) / (b[axis] - a[axis])));
    }
    poly = out;
  };
  clip(0, x0, false), clip(0, x1, true), clip(1, y0, false), clip(1, y1, true);
  double area = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  return std::abs(area) / 2;
}

// The convex hull (Andrew's monotone chain) of projected points.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0)
      --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0)
      --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

TEST(BopFormat, ATruncatedObjectCountsItsWholeSilhouette) {
  // The box alone in front of a wall, a third of it beyond the image's right edge. Its silhouette
  // is the convex hull of its projected corners: px_count_all must be the whole hull's area
  // (BOP renders on a larger canvas), the mask the part inside the image.
  const synth::PinholeCamera cam = synth::ycb_k1_camera(320, 240);
  const std::vector<synth::SynthObject> objects = {synth::make_procedural_object("box")};
  synth::SceneSample scene;
  scene.t_w2c = Eigen::Vector3d(0, 0, 1.2);  // the table plane 1.2 m away, facing the camera
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 0.5, 0.2).normalized()).toRotationMatrix();
  // u = fx x / z + cx: the centre at 0.93 x the width.
  const double z = 0.7, x = (0.93 * cam.width - cam.cx) * z / cam.fx;
  scene.objects.push_back({0, R, Eigen::Vector3d(x, 0.01, z - 1.2)});
  synth::RenderOptions ro;
  ro.depth_noise.enabled = false;
  synth::Rng rng(1, 0);
  const synth::RenderedFrame f = synth::render_frame(objects, cam, scene, ro, rng);
  ASSERT_EQ(f.gt.size(), 1u);

  std::vector<Eigen::Vector2d> corners;
  const Bounds b = mesh_bounds(objects[0].mesh);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(),
                            (i & 4) ? b.max.z() : b.min.z());
    const Eigen::Vector3d c = f.gt[0].R_m2c * p + f.gt[0].t_m2c;
    corners.emplace_back(cam.fx * c.x() / c.z() + cam.cx, cam.fy * c.y() / c.z() + cam.cy);
  }
  const auto h = hull(corners);
  const double inf = 1e9, whole = clipped_area(h, -inf, inf, -inf, inf);
  const double inside = clipped_area(h, -0.5, cam.width - 0.5, -0.5, cam.height - 0.5);
  double perimeter = 0;
  for (size_t i = 0; i < h.size(); ++i)
    perimeter += (h[i] - h[(i + 1) % h.size()]).norm();
  ASSERT_LT(inside, 0.8 * whole);  // the case this test is about
  size_t mask = 0;
  for (uint8_t v : f.mask[0].data)
    mask += v != 0;
  EXPECT_NEAR(static_cast<double>(f.gt[0].px_count_all), whole, perimeter);
  EXPECT_NEAR(static_cast<double>(mask), inside, perimeter);
  EXPECT_EQ(f.gt[0].px_count_visib, static_cast<long long>(mask));  // nothing occludes it
  EXPECT_NEAR(f.gt[0].visib_fract, inside / whole, 2 * perimeter / whole);
  // The amodal box reaches beyond the image; the visible one stops at its last column.
  EXPECT_GT(f.gt[0].bbox_obj[0] + f.gt[0].bbox_obj[2], cam.width - 1);
  EXPECT_EQ(f.gt[0].bbox_visib[0] + f.gt[0].bbox_visib[2], cam.width - 1);
}

TEST(BopFormat, BoxesAreMaxMinusMinAsTheToolkitWritesThem) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  size_t checked = 0;
  for (const auto& s : d.scenes()) {
    for (const auto& f : s.frames) {
      for (size_t g = 0; g < f.gt.size(); ++g) {
        const Image8 m = d.load_mask_visib(f, g);
        int x0 = m.width, y0 = m.height, x1 = -1, y1 = -1;
        for (int y = 0; y < m.height; ++y)
          for (int x = 0; x < m.width; ++x)
            if (m.data[static_cast<size_t>(y) * m.width + x]) {
              x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y),
              y1 = std::max(y1, y);
            }
        const std::array<int, 4> want = x1 < 0 ? std::array<int, 4>{-1, -1, -1, -1}
                                               : std::array<int, 4>{x0, y0, x1 - x0, y1 - y0};
        EXPECT_EQ(f.gt_info[g].bbox_visib, want);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 5u);
}

// Whether T (model frame, metres) maps the object's vertices onto vertices of the same colour.
bool vertices_invariant(const synth::SynthObject& o, const Eigen::Matrix4d& T) {
  const Mesh& m = o.mesh;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const Eigen::Vector3f q =
        (T.topLeftCorner<3, 3>() * m.positions[i].cast<double>() + T.topRightCorner<3, 1>())
            .cast<float>();
    size_t best = 0;
    float best_d = std::numeric_limits<float>::infinity();
    for (size_t j = 0; j < m.positions.size(); ++j) {
      const float dist = (m.positions[j] - q).squaredNorm();
      if (dist < best_d) best_d = dist, best = j;
    }
    if (best_d > 1e-12f || m.colors[best] != m.colors[i]) return false;
  }
  return true;
}

// Whether the texture at random points of the object's surface is unchanged by T.
bool texture_invariant(const synth::SynthObject& o, const Eigen::Matrix4d& T) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  size_t differ = 0, n = 2000;
  for (size_t k = 0; k < n; ++k) {
    const auto& t = o.mesh.triangles[rng() % o.mesh.triangles.size()];
    float a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Eigen::Vector3f p = o.mesh.positions[t[0]] +
                              a * (o.mesh.positions[t[1]] - o.mesh.positions[t[0]]) +
                              b * (o.mesh.positions[t[2]] - o.mesh.positions[t[0]]);
    const Eigen::Vector3f q =
        (T.topLeftCorner<3, 3>() * p.cast<double>() + T.topRightCorner<3, 1>()).cast<float>();
    differ += (synth::albedo(o.texture, p) - synth::albedo(o.texture, q)).norm() > 1e-5f;
  }
  return differ <= n / 1000;  // points within float rounding of a stripe's edge
}

TEST(BopFormat, TheCansFlipSymmetryHoldsAndIsListed) {
  Eigen::Matrix4d flip_x = Eigen::Matrix4d::Identity();
  flip_x(1, 1) = flip_x(2, 2) = -1;
  const synth::SynthObject can = synth::make_procedural_object("can");
  EXPECT_TRUE(vertices_invariant(can, flip_x));
  EXPECT_TRUE(texture_invariant(can, flip_x));
  // The checks can fail: the box's checkers are not flip symmetric, nor is the mug (handle).
  EXPECT_FALSE(texture_invariant(synth::make_procedural_object("box"), flip_x));
  EXPECT_FALSE(vertices_invariant(synth::make_procedural_object("mug"), flip_x));

  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const auto info = bop::read_models_info((dir.path() / "models" / "models_info.json").string());
  const bop::ObjectInfo& c = info.at(2);  // the can
  ASSERT_EQ(c.symmetries_discrete.size(), 1u);
  EXPECT_EQ(c.symmetries_discrete[0], flip_x);
  ASSERT_EQ(c.symmetries_continuous.size(), 1u);
  for (int id : {1, 3, 4, 5})
    EXPECT_FALSE(info.at(id).has_symmetry()) << id;
  // MSSD of the can turned upside down: 0 with the flip, its full height without.
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : can.mesh.positions)
    pts.push_back(p.cast<double>() * 1000.0);
  const bop19::PoseMm gt{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 800)};
  const bop19::PoseMm est{flip_x.topLeftCorner<3, 3>(), gt.t};
  EXPECT_LT(bop19::mssd(est, gt, pts, bop19::symmetry_transformations(c)), 1e-6);
  bop::ObjectInfo continuous_only = c;
  continuous_only.symmetries_discrete.clear();
  // Without it no turn about z undoes the flip: a rim point goes to the opposite rim, the
  // can's diameter sqrt(68^2 + 100^2) mm away.
  EXPECT_NEAR(bop19::mssd(est, gt, pts, bop19::symmetry_transformations(continuous_only)),
              std::sqrt(68.0 * 68.0 + 100.0 * 100.0), 1.0);
}

// inout.parse_result_filename: METHOD_DATASET-SPLIT[-SPLITTYPE][_ID].csv.
struct Parsed {
  std::string method, dataset, split, split_type;
};
Parsed parse_like_the_toolkit(const std::string& file) {
  const std::string name = file.substr(0, file.find('.'));
  std::vector<std::string> parts, info;
  size_t pos = 0;
  for (size_t next; (next = name.find('_', pos)) != std::string::npos; pos = next + 1)
    parts.push_back(name.substr(pos, next - pos));
  parts.push_back(name.substr(pos));
  pos = 0;
  for (size_t next; (next = parts.at(1).find('-', pos)) != std::string::npos; pos = next + 1)
    info.push_back(parts[1].substr(pos, next - pos));
  info.push_back(parts[1].substr(pos));
  return {parts[0], info.at(0), info.size() > 1 ? info[1] : "", info.size() > 2 ? info[2] : ""};
}

TEST(BopFormat, ResultFileNamesParseBackToTheDatasetAndSplit) {
  const Parsed a = parse_like_the_toolkit(bop::results_csv_name("my_synth", "test"));
  EXPECT_EQ(a.method, "pvn3dvk");
  EXPECT_EQ(a.dataset, "mysynth");
  EXPECT_EQ(a.split, "test");
  const Parsed b = parse_like_the_toolkit(bop::results_csv_name("synth-v2", "test"));
  EXPECT_EQ(b.dataset, "synthv2");
  EXPECT_EQ(b.split, "test");
  // train_pbr is split "train" of type "pbr": the toolkit reads the folder train_pbr.
  const Parsed c = parse_like_the_toolkit(bop::results_csv_name("ycbv", "train_pbr"));
  EXPECT_EQ(c.dataset, "ycbv");
  EXPECT_EQ(c.split, "train");
  EXPECT_EQ(c.split_type, "pbr");
  const Parsed d = parse_like_the_toolkit(bop::results_csv_name("data.v1", "test"));
  EXPECT_EQ(d.dataset, "datav1");
  bool exact = true;
  EXPECT_EQ(bop::toolkit_split_name("test_a_b", &exact), "test-ab");
  EXPECT_FALSE(exact);
  EXPECT_EQ(bop::toolkit_split_name("train_pbr", &exact), "train-pbr");
  EXPECT_TRUE(exact);
  EXPECT_EQ(bop::toolkit_dataset_name("__"), "dataset");
}

}  // namespace
}  // namespace pvn3d
