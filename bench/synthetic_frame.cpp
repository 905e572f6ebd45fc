#include "bench/synthetic_frame.h"

#include "host/synth/camera.h"
#include "host/synth/frame_renderer.h"
#include "host/synth/objects.h"
#include "host/synth/random.h"
#include "host/synth/scene_sampler.h"

namespace pvn3d::bench {

SyntheticFrame render_synthetic_frame(int width, int height, uint64_t seed) {
  const std::vector<synth::SynthObject> objects = synth::resolve_objects("default", {});
  const synth::PinholeCamera camera = synth::ycb_k1_camera(width, height);
  synth::Rng rng(seed, 0);
  const synth::SceneSample scene = synth::sample_scene(objects, camera, {}, rng);
  synth::RenderOptions render;
  render.full_masks = false;
  const synth::RenderedFrame f = synth::render_frame(objects, camera, scene, render, rng);
  SyntheticFrame out;
  out.width = width;
  out.height = height;
  out.rgb = f.rgb.data;
  out.depth = f.depth.data;
  out.k = {static_cast<float>(camera.fx), static_cast<float>(camera.fy),
           static_cast<float>(camera.cx), static_cast<float>(camera.cy)};
  out.units_per_metre = static_cast<float>(1000.0 / render.depth_scale_mm);
  return out;
}

}  // namespace pvn3d::bench
