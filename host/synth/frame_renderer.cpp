#include "host/synth/frame_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "host/synth/rasterizer.h"
#include "host/synth/shapes.h"

namespace pvn3d::synth {

namespace {

// The table: a 4 m square around the look-at point in world coordinates, tessellated so that
// near-plane clipping only ever cuts tiles far outside the view.
Mesh table_mesh(const Eigen::Vector3d& centre) {
  Mesh m = make_plane(4.f, 4.f, 0.5f);
  for (auto& p : m.positions)
    p += centre.cast<float>();
  return m;
}

// BOP's box of a mask (the toolkit's misc.calc_2d_bbox): [x_min, y_min, x_max - x_min,
// y_max - y_min], so a one-pixel mask is [x, y, 0, 0]; [-1, -1, -1, -1] for an empty mask.
// `offset_x`, `offset_y` shift the mask's pixel coordinates (the large canvas below).
std::array<int, 4> mask_bbox(const std::vector<uint8_t>& mask, int w, int h, int offset_x = 0,
                             int offset_y = 0) {
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (mask[static_cast<size_t>(y) * w + x]) {
        x0 = std::min(x0, x), x1 = std::max(x1, x);
        y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
  if (x1 < 0) return {-1, -1, -1, -1};
  return {x0 - offset_x, y0 - offset_y, x1 - x0, y1 - y0};
}

}  // namespace

RenderedFrame render_frame(const std::vector<SynthObject>& objects, const PinholeCamera& cam,
                           const SceneSample& scene, const RenderOptions& options, Rng& rng) {
  const int W = cam.width, H = cam.height;
  const size_t N = static_cast<size_t>(W) * H;
  GBuffer g(W, H);

  // Draw 0 is the table, draw i >= 1 the i-th placed object, then the occluders of a sequence,
  // then the distractors (clutter that hides what it covers and has no ground truth).
  const Mesh table = table_mesh(scene.look_at);
  struct Draw {
    const Mesh* mesh;
    const Texture* texture;
    Eigen::Matrix3d R_m2c;
    Eigen::Vector3d t_m2c;
  };
  std::vector<Draw> draws;
  draws.push_back({&table, &scene.table, scene.R_w2c, scene.t_w2c});
  for (const auto& p : scene.objects) {
    const SynthObject& o = objects[p.object];
    draws.push_back(
        {&o.mesh, &o.texture, scene.R_w2c * p.R_m2w, scene.R_w2c * p.t_m2w + scene.t_w2c});
  }
  for (const auto& occ : scene.occluders)
    draws.push_back(
        {&occ.mesh, &occ.texture, scene.R_w2c * occ.R_m2w, scene.R_w2c * occ.t_m2w + scene.t_w2c});
  for (const auto& p : scene.distractors) {
    const SynthObject& o = scene.distractor_objects.at(p.object);
    draws.push_back(
        {&o.mesh, &o.texture, scene.R_w2c * p.R_m2w, scene.R_w2c * p.t_m2w + scene.t_w2c});
  }
  for (size_t d = 0; d < draws.size(); ++d) {
    rasterize(cam, *draws[d].mesh, draws[d].R_m2c.cast<float>(), draws[d].t_m2c.cast<float>(),
              static_cast<int32_t>(d), g);
  }

  RenderedFrame f;
  f.rgb = Image8(W, H, 3);
  std::vector<float> cos_inc(N, 1.f);
  const Eigen::Vector3d light_c = scene.R_w2c * scene.light_w;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      Eigen::Vector3d colour(0.16, 0.16, 0.18);  // beyond the table
      if (g.id[i] >= 0) {
        const Draw& d = draws[g.id[i]];
        const auto& t = d.mesh->triangles[g.tri[i]];
        const float b1 = g.b1[i], b2 = g.b2[i], b0 = 1.f - b1 - b2;
        const Eigen::Vector3f p = b0 * d.mesh->positions[t[0]] + b1 * d.mesh->positions[t[1]] +
                                  b2 * d.mesh->positions[t[2]];
        const Eigen::Vector3f n =
            b0 * d.mesh->normals[t[0]] + b1 * d.mesh->normals[t[1]] + b2 * d.mesh->normals[t[2]];
        Eigen::Vector3d nc = (d.R_m2c * n.cast<double>()).normalized();
        const Eigen::Vector3d ray =
            Eigen::Vector3d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0).normalized();
        if (nc.dot(ray) > 0) nc = -nc;  // light the side the camera sees
        cos_inc[i] = static_cast<float>(std::abs(nc.dot(ray)));
        const double shade = scene.ambient + scene.diffuse * std::max(0.0, nc.dot(light_c));
        colour = albedo(*d.texture, p).cast<double>() * shade;
      }
      uint8_t* px = f.rgb.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        const double v = colour[c] * 255.0 + options.rgb_noise * rng.normal();
        px[c] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  }

  const std::vector<float> depth_m = sensor_depth(g.depth, cos_inc, W, H, options.depth_noise, rng);
  f.depth = Image16(W, H);
  const double raw_per_m = 1000.0 / options.depth_scale_mm;
  for (size_t i = 0; i < N; ++i) {
    const double raw = std::round(depth_m[i] * raw_per_m);
    f.depth.data[i] = raw >= 1 && raw <= 65535 ? static_cast<uint16_t>(raw) : 0;
  }

  std::vector<uint8_t> full(N), large(9 * N);
  PinholeCamera large_cam = cam;
  large_cam.width = 3 * W;
  large_cam.height = 3 * H;
  large_cam.cx += W;
  large_cam.cy += H;
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    const Draw& d = draws[k + 1];
    InstanceGt gt;
    gt.object = scene.objects[k].object;
    gt.R_m2c = d.R_m2c;
    gt.t_m2c = d.t_m2c;
    Image8 visib(W, H, 1);
    for (size_t i = 0; i < N; ++i)
      if (g.id[i] == static_cast<int32_t>(k + 1)) visib.data[i] = 255, ++gt.px_count_visib;
    // The whole silhouette, also where it leaves the image, as the toolkit's calc_gt_info.py
    // counts it: on a canvas three times the image in each direction with the image in the
    // middle, so visib_fract of a truncated object is its visible share of all of it. mask/ is
    // the canvas's middle.
    std::fill(large.begin(), large.end(), 0);
    gt.px_count_all = static_cast<long long>(rasterize_coverage(
        large_cam, *d.mesh, d.R_m2c.cast<float>(), d.t_m2c.cast<float>(), large));
    for (int y = 0; y < H; ++y)
      std::copy_n(large.begin() + (static_cast<size_t>(y + H) * 3 * W + W), W,
                  full.begin() + static_cast<size_t>(y) * W);
    for (size_t i = 0; i < N; ++i)
      gt.px_count_valid += full[i] && f.depth.data[i] != 0;
    gt.visib_fract = gt.px_count_all > 0 ? static_cast<double>(gt.px_count_visib) /
                                               static_cast<double>(gt.px_count_all)
                                         : 0.0;
    // Both boxes as calc_gt_info.py makes them: the amodal one from the large canvas, and
    // [-1, -1, -1, -1] for both when nothing of the object is visible.
    gt.bbox_visib = mask_bbox(visib.data, W, H);
    gt.bbox_obj = gt.px_count_visib > 0 ? mask_bbox(large, 3 * W, 3 * H, W, H)
                                        : std::array<int, 4>{-1, -1, -1, -1};
    if (options.full_masks) {
      Image8 m(W, H, 1);
      m.data = full;
      f.mask.push_back(std::move(m));
    }
    f.mask_visib.push_back(std::move(visib));
    f.gt.push_back(gt);
  }
  return f;
}

}  // namespace pvn3d::synth
