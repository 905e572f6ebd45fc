// pvn3d synth: generate a synthetic RGB-D dataset in BOP format (host/synth/generator.h).
#include <cstdio>
#include <iostream>

#include "host/cli/args.h"
#include "host/cli/commands.h"
#include "host/cli/progress.h"
#include "host/synth/generator.h"

namespace pvn3d::cli {

const char* const kSynthUsage =
    "  synth --out DIR [options]   generate a synthetic RGB-D dataset in BOP format\n"
    "      --frames N (1000)  --seed S (0)  --split NAME (test)  --frames-per-scene N (100)\n"
    "      --width W --height H (640 480)  --K fx,fy,cx,cy (YCB-Video K1, scaled to the size)\n"
    "      --objects LIST (default: box,can,mug,clamp,clamp_xl; 'all' adds the installed meshes\n"
    "        bunny and parasaurolophus from opencv-doc; or name them)\n"
    "      --mesh PATH[@DIAMETER_MM] (repeatable: any PLY/OFF mesh, rescaled, default 150 mm)\n"
    "      --min-objects N (3) --max-objects N (6)  --min-distance M --max-distance M (0.5 1.2)\n"
    "      --threads N (all cores)  --no-depth-noise  --no-full-masks\n"
    "      --overwrite (replace OUT/SPLIT and OUT/models)\n";

int synth_command(int argc, char** argv) {
  const Args a("synth", argc, argv,
               {{"--out", true},
                {"--frames", true},
                {"--seed", true},
                {"--split", true},
                {"--frames-per-scene", true},
                {"--width", true},
                {"--height", true},
                {"--K", true},
                {"--objects", true},
                {"--mesh", true},
                {"--min-objects", true},
                {"--max-objects", true},
                {"--min-distance", true},
                {"--max-distance", true},
                {"--threads", true},
                {"--no-depth-noise", false},
                {"--no-full-masks", false},
                {"--overwrite", false}});
  if (!a.positional().empty())
    throw std::runtime_error("synth: unexpected '" + a.positional()[0] + "'");
  if (!a.has("--out")) throw std::runtime_error("synth: --out DIR is required");
  synth::SynthOptions o;
  o.out_dir = *a.get("--out");
  o.frames = static_cast<int>(a.integer("--frames", 1000, 1, 10'000'000));
  o.seed = static_cast<uint64_t>(a.integer("--seed", 0, 0, (1LL << 62)));
  o.split = a.get("--split", "test");
  o.frames_per_scene = static_cast<int>(a.integer("--frames-per-scene", 100, 1, 1'000'000));
  const int w = static_cast<int>(a.integer("--width", 640, 8, 8192));
  const int h = static_cast<int>(a.integer("--height", 480, 8, 8192));
  o.camera = synth::ycb_k1_camera(w, h);
  if (const auto k = a.get("--K")) {
    const auto v = parse_number_list("--K", *k);
    if (v.size() != 4) throw std::runtime_error("synth: --K needs fx,fy,cx,cy");
    o.camera.fx = v[0], o.camera.fy = v[1], o.camera.cx = v[2], o.camera.cy = v[3];
  }
  std::vector<synth::MeshSpec> meshes;
  for (const auto& m : a.all("--mesh"))
    meshes.push_back(synth::parse_mesh_spec(m));
  o.objects = synth::resolve_objects(a.get("--objects", "default"), meshes);
  o.scene.min_objects = static_cast<int>(a.integer("--min-objects", 3, 1, 1000));
  o.scene.max_objects = static_cast<int>(a.integer("--max-objects", 6, 1, 1000));
  o.scene.min_distance = a.number("--min-distance", 0.5);
  o.scene.max_distance = a.number("--max-distance", 1.2);
  o.threads = static_cast<int>(a.integer("--threads", 0, 0, 1024));
  o.render.depth_noise.enabled = !a.has("--no-depth-noise");
  o.render.full_masks = !a.has("--no-full-masks");
  o.overwrite = a.has("--overwrite");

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
  return 0;
}

}  // namespace pvn3d::cli
