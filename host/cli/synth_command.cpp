// pvn3d synth: generate a synthetic RGB-D dataset in BOP format (host/synth/generator.h).
#include <cstdio>
#include <iostream>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/cli/progress.h"
#include "host/synth/generator.h"

namespace pvn3d::cli {

namespace {

struct SynthArgs {
  std::string out, split = "test", k, objects = "default";
  std::vector<std::string> meshes;
  long long frames = 1000, seed = 0, frames_per_scene = 100, width = 640, height = 480;
  long long min_objects = 3, max_objects = 6, copies = 1, threads = 0;
  long long min_distractors = 0, max_distractors = 0;
  double min_distance = 0.5, max_distance = 1.2, min_elevation = 30, max_elevation = 80;
  bool no_depth_noise = false, no_full_masks = false, overwrite = false;
  bool sequence = false, moving_object = false;
  long long occlusion_frames = 10, occlusion_start = 20;
};

int synth_command(int argc, char** argv) {
  CLI::App app{kSynthCommand.summary, "pvn3d synth"};
  configure_app(app, exit_status_footer());
  SynthArgs a;
  app.add_option("--out", a.out, "the dataset folder to write")->type_name("DIR")->required();
  app.add_option("--frames", a.frames, "frames to render (1000)")
      ->type_name("N")
      ->transform(integer_in(1, 10'000'000));
  app.add_option("--seed", a.seed, "the same seed gives the same dataset (0)")
      ->type_name("S")
      ->transform(integer_in(0, 1LL << 62));
  app.add_option("--split", a.split, "the split folder (test)")->type_name("NAME");
  app.add_option("--frames-per-scene", a.frames_per_scene, "frames per scene folder (100)")
      ->type_name("N")
      ->transform(integer_in(1, 1'000'000));
  app.add_option("--width", a.width, "image width (640)")
      ->type_name("W")
      ->transform(integer_in(8, 8192));
  app.add_option("--height", a.height, "image height (480)")
      ->type_name("H")
      ->transform(integer_in(8, 8192));
  const CLI::Option* k =
      app.add_option("--K", a.k, "intrinsics (default: YCB-Video K1, scaled to the size)")
          ->type_name("fx,fy,cx,cy");
  app.add_option("--objects", a.objects,
                 "default (box,can,mug,clamp,clamp_xl), all (adds the meshes of opencv-doc: "
                 "bunny, parasaurolophus) or a list of names")
      ->type_name("LIST");
  app.add_option("--mesh", a.meshes, "any PLY/OFF mesh, rescaled to DIAMETER_MM (150); repeatable")
      ->type_name("PATH[@DIAMETER_MM]")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  app.add_option("--min-objects", a.min_objects,
                 "classes per scene, at least (3; 0 allows scenes without objects)")
      ->type_name("N")
      ->transform(integer_in(0, 1000));
  app.add_option("--max-objects", a.max_objects,
                 "classes per scene, at most (6; 0: no objects, an empty table)")
      ->type_name("N")
      ->transform(integer_in(0, 1000));
  app.add_option("--copies", a.copies, "instances of each class in a scene: 1 to K (1)")
      ->type_name("K")
      ->transform(integer_in(1, 20));
  app.add_option("--min-distractors", a.min_distractors,
                 "clutter of no class (random boxes, cylinders, cones, balls, slabs), at least (0)")
      ->type_name("N")
      ->transform(integer_in(0, 100));
  app.add_option("--max-distractors", a.max_distractors, "clutter objects, at most (0)")
      ->type_name("N")
      ->transform(integer_in(0, 100));
  app.add_option("--min-elevation", a.min_elevation,
                 "camera elevation above the table in degrees, at least (30)")
      ->type_name("DEG")
      ->check(finite_number());
  app.add_option("--max-elevation", a.max_elevation,
                 "at most (80; 89 looks straight down: an empty table is then a flat wall)")
      ->type_name("DEG")
      ->check(finite_number());
  app.add_option("--min-distance", a.min_distance, "nearest object distance in metres (0.5)")
      ->type_name("M")
      ->check(finite_number());
  app.add_option("--max-distance", a.max_distance, "farthest object distance in metres (1.2)")
      ->type_name("M")
      ->check(finite_number());
  app.add_option("--threads", a.threads, "rendering threads (0: all cores)")
      ->type_name("N")
      ->transform(integer_in(0, 1024));
  app.add_flag("--no-depth-noise", a.no_depth_noise, "exact depth (no Kinect-like noise)");
  app.add_flag("--no-full-masks", a.no_full_masks, "skip the unoccluded masks (mask/)");
  app.add_flag("--overwrite", a.overwrite, "replace OUT/SPLIT and OUT/models");
  app.add_flag("--sequence", a.sequence,
               "video: each scene folder one shot of one scene, the camera moving smoothly");
  app.add_flag("--moving-object", a.moving_object,
               "with --sequence: one object slides and turns on the table");
  app.add_option("--occlusion-frames", a.occlusion_frames,
                 "with --sequence: frames an occluder hides that object completely (10; 0: none)")
      ->type_name("N")
      ->transform(integer_in(0, 1'000'000));
  app.add_option("--occlusion-start", a.occlusion_start,
                 "with --sequence: the frame the occluder starts to slide in (20)")
      ->type_name("F")
      ->transform(integer_in(0, 1'000'000));
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  synth::SynthOptions o;
  o.out_dir = a.out;
  o.frames = static_cast<int>(a.frames);
  o.seed = static_cast<uint64_t>(a.seed);
  o.split = a.split;
  o.frames_per_scene = static_cast<int>(a.frames_per_scene);
  const int w = static_cast<int>(a.width);
  const int h = static_cast<int>(a.height);
  o.camera = synth::ycb_k1_camera(w, h);
  if (*k) {
    const auto v = parse_number_list("--K", a.k);
    if (v.size() != 4) throw UsageError("--K", "expected 4 numbers fx,fy,cx,cy, got '" + a.k + "'");
    o.camera.fx = v[0], o.camera.fy = v[1], o.camera.cx = v[2], o.camera.cy = v[3];
  }
  std::vector<synth::MeshSpec> meshes;
  for (const auto& m : a.meshes)
    meshes.push_back(synth::parse_mesh_spec(m));
  o.objects = synth::resolve_objects(a.objects, meshes);
  o.scene.min_objects = static_cast<int>(a.min_objects);
  o.scene.max_objects = static_cast<int>(a.max_objects);
  o.scene.max_copies = static_cast<int>(a.copies);
  o.scene.min_distractors = static_cast<int>(a.min_distractors);
  o.scene.max_distractors = static_cast<int>(a.max_distractors);
  o.scene.min_elevation_deg = a.min_elevation;
  o.scene.max_elevation_deg = a.max_elevation;
  o.scene.min_distance = a.min_distance;
  o.scene.max_distance = a.max_distance;
  o.threads = static_cast<int>(a.threads);
  o.render.depth_noise.enabled = !a.no_depth_noise;
  o.render.full_masks = !a.no_full_masks;
  o.overwrite = a.overwrite;
  o.sequence = a.sequence;
  o.sequence_options.moving_object = a.moving_object;
  o.sequence_options.occlusion_frames = static_cast<int>(a.occlusion_frames);
  o.sequence_options.occlusion_start = static_cast<int>(a.occlusion_start);
  if (!a.sequence && (a.moving_object || app.count("--occlusion-frames") > 0 ||
                      app.count("--occlusion-start") > 0))
    throw UsageError("--moving-object", "--moving-object and --occlusion-* need --sequence");

  std::cout << "synth: " << o.frames << " frames " << w << "x" << h << ", seed " << o.seed
            << ", objects:";
  for (size_t i = 0; i < o.objects.size(); ++i)
    std::cout << " " << i + 1 << "=" << o.objects[i].name;
  std::cout << std::endl;  // before the progress line on stderr
  Progress bar("synth", static_cast<size_t>(o.frames));
  const auto s = synth::generate_dataset(o, [&](size_t done, size_t) { bar.update(done); });
  bar.finish();
  std::printf(
      "synth: wrote %d frames in %d scene(s), %zu instances, to %s/%s in %.1f s (%.1f "
      "frames/s)\n",
      s.frames, s.scenes, s.instances, o.out_dir.c_str(), o.split.c_str(), s.seconds,
      s.frames / s.seconds);
  return kExitOk;
}

}  // namespace

const Command kSynthCommand{"synth", "generate a synthetic RGB-D dataset in BOP format",
                            synth_command};

}  // namespace pvn3d::cli
