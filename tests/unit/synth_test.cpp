// The synthetic generator: determinism, the 1.0x / 1.3x pair, resting poses, masks and the
// sensor-depth model.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "host/eval/bop_dataset.h"
#include "host/synth/depth_noise.h"
#include "host/synth/frame_renderer.h"
#include "host/synth/objects.h"
#include "host/synth/scene_sampler.h"
#include "tests/support/mini_dataset.h"
#include "tests/support/temp_dir.h"

namespace pvn3d::synth {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Synth, SameSeedSameBytesWhateverTheThreadCount) {
  test::TempDir a, b;
  auto oa = test::mini_dataset_options(a.path().string());
  auto ob = test::mini_dataset_options(b.path().string());
  oa.threads = 1;
  ob.threads = 3;
  generate_dataset(oa);
  generate_dataset(ob);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a.path())) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a.path());
    ASSERT_TRUE(fs::exists(b.path() / rel)) << rel;
    EXPECT_EQ(bytes_of(e.path()), bytes_of(b.path() / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 20u);
}

TEST(Synth, AnotherSeedAnotherDataset) {
  test::TempDir a, b;
  auto oa = test::mini_dataset_options(a.path().string());
  auto ob = test::mini_dataset_options(b.path().string());
  ob.seed = 8;
  generate_dataset(oa);
  generate_dataset(ob);
  const fs::path rgb = fs::path("test") / "000000" / "rgb" / "000000.png";
  EXPECT_NE(bytes_of(a.path() / rgb), bytes_of(b.path() / rgb));
}

TEST(Synth, RefusesToMixIntoAnExistingSplit) {
  test::TempDir a;
  auto o = test::mini_dataset_options(a.path().string());
  o.frames = 1;
  generate_dataset(o);
  EXPECT_THROW(generate_dataset(o), std::runtime_error);
  o.overwrite = true;
  EXPECT_NO_THROW(generate_dataset(o));
}

TEST(Synth, ExtraLargeClampIsTheClampScaledWithTheSameTexture) {
  const SynthObject l = make_procedural_object("clamp"), xl = make_procedural_object("clamp_xl");
  ASSERT_EQ(l.mesh.positions.size(), xl.mesh.positions.size());
  for (size_t i = 0; i < l.mesh.positions.size(); ++i) {
    EXPECT_LT((xl.mesh.positions[i] - 1.3f * l.mesh.positions[i]).norm(), 1e-6f) << i;
    EXPECT_EQ(xl.mesh.colors[i], l.mesh.colors[i]) << i;
  }
  const Eigen::Vector3f p(0.013f, -0.004f, 0.021f);
  EXPECT_LT((albedo(xl.texture, 1.3f * p) - albedo(l.texture, p)).norm(), 1e-5f);
  EXPECT_GT(mesh_diameter(xl.mesh), 0.15);  // elongated: 16 cm long at 1.0x
}

TEST(Synth, ProceduralObjectsAreCentredOnTheirBoundingBox) {
  for (const auto& name : procedural_object_names()) {
    const SynthObject o = make_procedural_object(name);
    EXPECT_LT(mesh_bounds(o.mesh).center().norm(), 1e-6) << name;
    EXPECT_EQ(o.mesh.normals.size(), o.mesh.positions.size()) << name;
    EXPECT_GT(o.mesh.positions.size(), 300u) << name;  // dense enough for ADD and colours
  }
}

// Whether some direction in the table plane separates the two point sets' projections (their xy
// convex hulls are disjoint, so the objects cannot interpenetrate).
bool separated_in_xy(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  for (int k = 0; k < 720; ++k) {
    const double t = k * M_PI / 720;
    const Eigen::Vector2d dir(std::cos(t), std::sin(t));
    double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
    for (const auto& p : a) {
      amin = std::min(amin, dir.dot(p.head<2>()));
      amax = std::max(amax, dir.dot(p.head<2>()));
    }
    for (const auto& p : b) {
      bmin = std::min(bmin, dir.dot(p.head<2>()));
      bmax = std::max(bmax, dir.dot(p.head<2>()));
    }
    if (amax < bmin || bmax < amin) return true;
  }
  return false;
}

TEST(Synth, ObjectsRestOnTheTableWithoutOverlapInView) {
  const auto objects = resolve_objects("default", {});
  const PinholeCamera cam = ycb_k1_camera(640, 480);
  SceneOptions opt;
  for (uint64_t s = 0; s < 15; ++s) {
    Rng rng(3, s);
    const SceneSample sc = sample_scene(objects, cam, opt, rng);
    ASSERT_GE(sc.objects.size(), 1u);
    ASSERT_LE(sc.objects.size(), 6u);
    // The camera looks down from 0.5-1.2 m.
    const Eigen::Vector3d eye = -sc.R_w2c.transpose() * sc.t_w2c;
    EXPECT_GE((eye - sc.look_at).norm(), 0.5 - 1e-9);
    EXPECT_LE((eye - sc.look_at).norm(), 1.2 + 1e-9);
    EXPECT_LT(sc.R_w2c.row(2).z(), 0);  // forward points down
    EXPECT_NEAR(sc.R_w2c.determinant(), 1.0, 1e-12);
    std::vector<std::vector<Eigen::Vector3d>> posed;
    for (const auto& p : sc.objects) {
      posed.emplace_back();
      const auto& verts = objects[p.object].mesh.positions;
      for (size_t v = 0; v < verts.size(); v += 7)
        posed.back().push_back(p.R_m2w * verts[v].cast<double>() + p.t_m2w);
    }
    for (size_t a = 0; a < posed.size(); ++a)
      for (size_t b = 0; b < a; ++b)
        EXPECT_TRUE(separated_in_xy(posed[a], posed[b])) << "scene " << s << " " << a << " " << b;
    for (const auto& p : sc.objects) {
      double min_z = 1e9;
      for (const auto& v : objects[p.object].mesh.positions)
        min_z = std::min(min_z, (p.R_m2w * v.cast<double>() + p.t_m2w).z());
      EXPECT_NEAR(min_z, 0.0, 1e-9) << "scene " << s;  // resting on z = 0
      // The centre projects inside the image.
      const Eigen::Vector3d c = sc.R_w2c * p.t_m2w + sc.t_w2c;
      const double u = cam.fx * c.x() / c.z() + cam.cx, v = cam.fy * c.y() / c.z() + cam.cy;
      EXPECT_TRUE(u > 0 && u < 640 && v > 0 && v < 480) << u << " " << v;
    }
  }
}

TEST(Synth, MasksAndStatisticsAgree) {
  test::TempDir dir;
  test::make_mini_dataset(dir.path().string());
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  for (const auto& scene : d.scenes()) {
    for (const auto& f : scene.frames) {
      for (size_t g = 0; g < f.gt.size(); ++g) {
        const auto& info = f.gt_info[g];
        const std::string full =
            (fs::path(f.scene_dir) / "mask" /
             (bop::bop_id(f.im_id) + "_" + bop::bop_id(static_cast<int>(g)) + ".png"))
                .string();
        const Image8 m = read_image8(full, 1), v = d.load_mask_visib(f, g);
        long long all = 0;
        for (size_t i = 0; i < m.data.size(); ++i) {
          all += m.data[i] != 0;
          if (v.data[i]) {
            EXPECT_TRUE(m.data[i]) << "visible pixel outside the silhouette";
          }
        }
        // mask/ is the silhouette inside the image; px_count_all counts all of it (BOP's larger
        // canvas, tests/unit/bop_format_test.cpp), so it is at least the mask.
        EXPECT_LE(all, info.px_count_all);
        EXPECT_LE(info.px_count_valid, all);
        EXPECT_NEAR(
            info.visib_fract,
            info.px_count_all ? static_cast<double>(info.px_count_visib) / info.px_count_all : 0.0,
            1e-12);
        // The object's centre projects inside its amodal box.
        const Eigen::Vector3d t = f.gt[g].t_m2c_mm;
        const Eigen::Vector3d uv = f.camera.K * t / t.z();
        EXPECT_GE(uv.x(), info.bbox_obj[0] - 1);
        EXPECT_LE(uv.x(), info.bbox_obj[0] + info.bbox_obj[2] + 1);
        EXPECT_GE(uv.y(), info.bbox_obj[1] - 1);
        EXPECT_LE(uv.y(), info.bbox_obj[1] + info.bbox_obj[3] + 1);
      }
    }
  }
}

TEST(Synth, CopiesPutSeveralInstancesOfAClassInAScene) {
  const auto objects = resolve_objects("default", {});
  const PinholeCamera cam = ycb_k1_camera(160, 120);
  SceneOptions opt;
  opt.max_copies = 3;
  opt.min_objects = opt.max_objects = 2;
  int scenes_with_copies = 0;
  for (uint64_t s = 0; s < 30; ++s) {
    Rng rng(5, s);
    const SceneSample sc = sample_scene(objects, cam, opt, rng);
    std::vector<int> per_class(objects.size(), 0);
    for (const auto& p : sc.objects)
      ++per_class[static_cast<size_t>(p.object)];
    int classes = 0, most = 0;
    for (int n : per_class) {
      classes += n > 0;
      most = std::max(most, n);
    }
    EXPECT_LE(classes, 2) << "scene " << s;
    EXPECT_LE(most, 3) << "scene " << s;
    scenes_with_copies += most >= 2;
  }
  // Copies are drawn 1..3 per class: about 2 in 3 classes get two or more.
  EXPECT_GE(scenes_with_copies, 15);
}

TEST(Synth, OneCopyAndNoClutterDrawTheSameScenesAsTheDefaults) {
  const auto objects = resolve_objects("default", {});
  const PinholeCamera cam = ycb_k1_camera(160, 120);
  SceneOptions plain, explicit_defaults;
  explicit_defaults.max_copies = 1;
  explicit_defaults.min_distractors = explicit_defaults.max_distractors = 0;
  for (uint64_t s = 0; s < 5; ++s) {
    Rng a(3, s), b(3, s);
    const SceneSample x = sample_scene(objects, cam, plain, a);
    const SceneSample y = sample_scene(objects, cam, explicit_defaults, b);
    ASSERT_EQ(x.objects.size(), y.objects.size());
    for (size_t i = 0; i < x.objects.size(); ++i) {
      EXPECT_EQ(x.objects[i].object, y.objects[i].object);
      EXPECT_EQ(x.objects[i].t_m2w, y.objects[i].t_m2w);
    }
    EXPECT_TRUE(y.distractors.empty());
    EXPECT_EQ(a.uniform(), b.uniform());  // the same number of draws
  }
}

TEST(Synth, DistractorsHideWhatTheyCoverAndHaveNoGroundTruth) {
  const auto objects = resolve_objects("default", {});
  const PinholeCamera cam = ycb_k1_camera(160, 120);
  SceneOptions opt;
  opt.min_distractors = 3;
  opt.max_distractors = 4;
  int changed_frames = 0;
  for (uint64_t s = 0; s < 8; ++s) {
    Rng rng(9, s);
    const SceneSample with = sample_scene(objects, cam, opt, rng);
    ASSERT_LE(with.distractors.size(), 4u);
    ASSERT_EQ(with.distractors.size(), with.distractor_objects.size());
    // A crowded scene may have no free footprint left for clutter; those frames show nothing.
    if (with.distractors.empty()) continue;
    SceneSample without = with;
    without.distractors.clear();
    RenderOptions ro;
    ro.depth_noise.enabled = false;
    ro.rgb_noise = 0;
    Rng r1(1, s), r2(1, s);
    const RenderedFrame a = render_frame(objects, cam, with, ro, r1);
    const RenderedFrame b = render_frame(objects, cam, without, ro, r2);
    ASSERT_EQ(a.gt.size(), with.objects.size());
    ASSERT_EQ(a.gt.size(), b.gt.size());
    size_t differing = 0, outside_masks = 0;
    for (size_t i = 0; i < a.depth.data.size(); ++i) {
      if (a.depth.data[i] == b.depth.data[i]) continue;
      ++differing;
      bool in_mask = false;
      for (const auto& m : b.mask_visib)
        in_mask = in_mask || m.data[i];
      outside_masks += !in_mask;
      // Clutter stands on the table or in front of what it covers: never farther away.
      if (b.depth.data[i] != 0 && a.depth.data[i] != 0) {
        EXPECT_LT(a.depth.data[i], b.depth.data[i]) << "scene " << s << " pixel " << i;
      }
    }
    changed_frames += outside_masks > 0;
    for (size_t g = 0; g < a.gt.size(); ++g) {
      EXPECT_LE(a.gt[g].px_count_visib, b.gt[g].px_count_visib);  // only ever hidden
      for (size_t i = 0; i < a.mask_visib[g].data.size(); ++i) {
        if (a.mask_visib[g].data[i]) {
          EXPECT_TRUE(b.mask_visib[g].data[i]);
        }
      }
    }
    EXPECT_GT(differing, 0u) << "scene " << s;
  }
  EXPECT_GE(changed_frames, 5);
}

TEST(Synth, ScenesWithoutObjectsAreEmptyTablesOrWalls) {
  test::TempDir dir;
  auto o = test::mini_dataset_options(dir.path().string());
  o.scene.min_objects = o.scene.max_objects = 0;
  o.scene.min_elevation_deg = o.scene.max_elevation_deg = 89;  // straight down: a flat wall
  const SynthSummary s = generate_dataset(o);
  EXPECT_EQ(s.instances, 0u);
  const auto d = bop::Dataset::open(dir.path().string(), "test");
  size_t frames = 0;
  for (const auto& scene : d.scenes())
    for (const auto& f : scene.frames) {
      EXPECT_TRUE(f.gt.empty());
      ++frames;
    }
  EXPECT_EQ(frames, 3u);
  o.scene.min_elevation_deg = 0;  // below the table
  o.overwrite = true;
  EXPECT_THROW(generate_dataset(o), std::invalid_argument);
}

TEST(Synth, MeshObjectsAreRescaledToTheirDiameter) {
  test::TempDir dir;
  std::ofstream(dir.file("tet.off")) << "OFF\n4 4 0\n0 0 0\n3 0 0\n0 4 0\n0 0 12\n"
                                        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const auto objs = resolve_objects("box", {parse_mesh_spec(dir.file("tet.off") + "@130")});
  ASSERT_EQ(objs.size(), 2u);
  EXPECT_EQ(objs[1].name, "tet");
  EXPECT_NEAR(mesh_diameter(objs[1].mesh), 0.13, 1e-6);  // sqrt(160) units in the file
  EXPECT_EQ(objs[1].mesh.colors.size(), 4u);
  EXPECT_THROW(parse_mesh_spec("x.off@-3"), std::runtime_error);
  EXPECT_THROW(resolve_objects("box,box", {}), std::runtime_error);
  EXPECT_THROW(resolve_objects("teapot", {}), std::runtime_error);
}

TEST(SensorDepth, NoiseGrowsWithDistanceAsTheModelSays) {
  // A fronto-parallel wall (cos 1, no edges inside) at 1.0 m and 2.0 m:
  // sigma = 0.0012 + 0.0019 (z - 0.4)^2 = 1.884 mm and 6.064 mm.
  const int w = 120, h = 120;
  DepthNoiseOptions o;
  o.dropout = 0;
  for (double z : {1.0, 2.0}) {
    std::vector<float> clean(w * h, static_cast<float>(z)), cosines(w * h, 1.f), out;
    Rng rng(1, 0);
    out = sensor_depth(clean, cosines, w, h, o, rng);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int y = 1; y < h - 1; ++y)
      for (int x = 1; x < w - 1; ++x) {
        const double e = out[y * w + x] - z;
        sum += e, sum2 += e * e, ++n;
      }
    const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), sigma, 0.03 * sigma) << "z " << z;
    EXPECT_NEAR(sum / n, 0.0, 0.1 * sigma);
  }
}

TEST(SensorDepth, HolesAtEdgesGrazingAnglesAndNothing) {
  const int w = 40, h = 40;
  std::vector<float> z(w * h), cosines(w * h, 1.f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      z[y * w + x] = x < 20 ? 0.8f : 1.2f;      // a 40 cm step at x = 19 | 20
      if (y >= 30) cosines[y * w + x] = 0.05f;  // 87 degrees: beyond grazing_end
    }
  z[5 * w + 5] = std::numeric_limits<float>::infinity();  // nothing drawn there
  DepthNoiseOptions o;
  o.dropout = 0;
  o.edge_drop = 1.0;
  Rng rng(2, 0);
  const auto out = sensor_depth(z, cosines, w, h, o, rng);
  for (int y = 0; y < 30; ++y) {
    EXPECT_EQ(out[y * w + 19], 0.f) << y;  // both sides of the step
    EXPECT_EQ(out[y * w + 20], 0.f) << y;
    if (y < 4 || y > 6) {
      EXPECT_GT(out[y * w + 10], 0.f) << y;
    }
  }
  EXPECT_EQ(out[5 * w + 5], 0.f);
  EXPECT_EQ(out[4 * w + 4], 0.f);  // next to the empty pixel: an edge
  for (int x = 0; x < w; ++x)
    EXPECT_EQ(out[35 * w + x], 0.f) << x;
  o.enabled = false;
  const auto exact = sensor_depth(z, cosines, w, h, o, rng);
  EXPECT_EQ(exact[35 * w + 3], 0.8f);
  EXPECT_EQ(exact[5 * w + 5], 0.f);
}

}  // namespace
}  // namespace pvn3d::synth
