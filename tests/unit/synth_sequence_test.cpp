// `pvn3d synth --sequence` (host/synth/sequence.h): the camera and the moving object move
// smoothly from frame to frame, the first frame is the sampled scene, and the occluder hides its
// object completely, in the rendered frames' ground truth, exactly in the frames it should.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "host/io/json_fields.h"
#include "host/synth/frame_renderer.h"
#include "host/synth/generator.h"
#include "host/synth/sequence.h"
#include "tests/support/temp_dir.h"

namespace pvn3d::synth {
namespace {

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

TEST(SynthSequence, CameraAndObjectMoveSmoothly) {
  const auto objects = resolve_objects("default", {});
  const PinholeCamera cam = ycb_k1_camera(640, 480);
  Rng rng(4, 1);
  const SceneSample base = sample_scene(objects, cam, SceneOptions{}, rng);
  SequenceOptions o;
  o.moving_object = true;
  const SceneSample first = sequence_frame(base, objects, o, 0);
  EXPECT_LT(angle_between(first.R_w2c, base.R_w2c), 1e-9);
  EXPECT_LT((first.t_w2c - base.t_w2c).norm(), 1e-9);
  double travelled = 0;
  for (int f = 1; f < 120; ++f) {
    const SceneSample a = sequence_frame(base, objects, o, f - 1);
    const SceneSample b = sequence_frame(base, objects, o, f);
    const Eigen::Vector3d eye_a = -a.R_w2c.transpose() * a.t_w2c;
    const Eigen::Vector3d eye_b = -b.R_w2c.transpose() * b.t_w2c;
    EXPECT_LT((eye_b - eye_a).norm(), 0.015) << "frame " << f;
    EXPECT_LT(angle_between(a.R_w2c, b.R_w2c), 0.02) << "frame " << f;
    // By hand, the steepest slope of A sin(2 pi f / 90): 6 cm x 2 pi / 90 = 4.2 mm a frame and
    // 20 degrees x 2 pi / 90 = 0.0244 rad a frame.
    EXPECT_LT((b.objects[0].t_m2w - a.objects[0].t_m2w).norm(), 0.0043) << "frame " << f;
    EXPECT_LT(angle_between(a.objects[0].R_m2w, b.objects[0].R_m2w), 0.0245) << "frame " << f;
    travelled += (b.objects[0].t_m2w - a.objects[0].t_m2w).norm();
    for (size_t i = 1; i < b.objects.size(); ++i) {  // the others stay put
      EXPECT_EQ(b.objects[i].t_m2w, base.objects[i].t_m2w);
    }
  }
  EXPECT_GT(travelled, 0.1);  // it does move
}

TEST(SynthSequence, TheOccluderHidesItsObjectForTheHoldFrames) {
  const auto objects = resolve_objects("default", {});
  const PinholeCamera cam = ycb_k1_camera(160, 120);
  Rng rng(5, 2);
  const SceneSample base = sample_scene(objects, cam, SceneOptions{}, rng);
  SequenceOptions o;
  o.occlusion_start = 3;
  o.occlusion_ramp = 4;
  o.occlusion_frames = 10;
  RenderOptions r;
  r.depth_noise.enabled = false;
  int hidden = 0;
  for (int f = 0; f < 24; ++f) {
    Rng noise(5, static_cast<uint64_t>(f));
    const RenderedFrame frame =
        render_frame(objects, cam, sequence_frame(base, objects, o, f), r, noise);
    ASSERT_FALSE(frame.gt.empty());
    const InstanceGt& g = frame.gt[0];
    if (sequence_fully_occluded(o, f)) {
      ++hidden;
      EXPECT_EQ(g.px_count_visib, 0) << "frame " << f;
    } else if (f < o.occlusion_start || f >= o.occlusion_start + 2 * o.occlusion_ramp + 10) {
      EXPECT_GT(g.visib_fract, 0.5) << "frame " << f;  // no occluder in view
    }
  }
  EXPECT_EQ(hidden, 10);
}

TEST(SynthSequence, GeneratesBopScenesWithPerFrameTruth) {
  test::TempDir dir;
  SynthOptions o;
  o.out_dir = dir.path().string();
  o.frames = 8;
  o.frames_per_scene = 4;
  o.camera = ycb_k1_camera(64, 48);
  o.objects = resolve_objects("default", {});
  o.sequence = true;
  o.sequence_options.occlusion_frames = 0;
  o.threads = 2;
  generate_dataset(o);
  for (const char* scene : {"000000", "000001"}) {
    const auto gt = read_json_file((dir.path() / "test" / scene / "scene_gt.json").string());
    const auto cams = read_json_file((dir.path() / "test" / scene / "scene_camera.json").string());
    ASSERT_EQ(gt.size(), 4u);
    ASSERT_EQ(cams.size(), 4u);
    // The same objects in every frame of a scene (one shot of one scene), another camera pose.
    EXPECT_EQ(gt["0"].size(), gt["3"].size());
    EXPECT_NE(cams["0"]["cam_t_w2c"], cams["3"]["cam_t_w2c"]);
  }
  const auto info = read_json_file((dir.path() / "dataset_info.json").string());
  EXPECT_EQ(info["sequence"]["occlusion_frames"], 0);
}

}  // namespace
}  // namespace pvn3d::synth
