#include "host/tracker/track_graph.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "kernels/camera.h"
#include "kernels/image_ops.h"
#include "kernels/track_icp.h"

namespace pvn3d::tracker {

float track_gate(const TrackGraphOptions& o, int i) {
  if (o.iterations <= 1 || i >= o.iterations - 1) return o.gate;
  const double f = static_cast<double>(i) / (o.iterations - 1);
  return static_cast<float>(o.initial_gate * std::pow(o.gate / o.initial_gate, f));
}

Graph build_track_graph(const TrackGraphOptions& o, const TrackModel& model) {
  const int64_t classes = static_cast<int64_t>(model.points.size());
  size_t most = 1;
  for (const auto& p : model.points)
    most = std::max(most, p.size());
  std::vector<float> words(classes * most * kernels::kTrackModelWords, 0.0f);
  std::vector<int32_t> counts(classes, 0);
  for (int64_t c = 0; c < classes; ++c) {
    const auto& pts = model.points[c];
    static const std::vector<std::array<float, 3>> kNone;
    const auto& nrm = static_cast<size_t>(c) < model.normals.size() ? model.normals[c] : kNone;
    counts[c] = static_cast<int32_t>(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      float* w = &words[(c * most + i) * kernels::kTrackModelWords];
      for (int d = 0; d < 3; ++d)
        w[d] = pts[i][d];
      if (!nrm.empty()) {
        for (int d = 0; d < 3; ++d)
          w[4 + d] = nrm[i][d];
        w[7] = 1.0f;
      }
    }
  }
  std::vector<std::byte> bytes(words.size() * sizeof(float));
  std::memcpy(bytes.data(), words.data(), bytes.size());

  Graph g;
  const TensorId depth = g.input("depth", i32({kernels::packed_depth_words(o.height, o.width)}));
  const TensorId camera = g.input("camera", f32({kernels::kCameraWords}));
  TensorId poses = g.input("poses", f32({o.slots, kernels::kTrackPoseWords}));
  const TensorId m =
      g.constant("model",
                 TensorDesc{Shape{classes, static_cast<int64_t>(most), kernels::kTrackModelWords},
                            DType::kF32},
                 std::move(bytes));
  const TensorId n = g.constant("counts", Shape{classes}, counts);
  auto association = [&](int i) {
    kernels::TrackAssociation a;
    a.width = o.width;
    a.height = o.height;
    a.gate = track_gate(o, i);
    a.tukey_c = a.gate;
    a.edge = o.depth_edge;
    a.model_normals = o.model_normals;
    return a;
  };
  for (int i = 0; i < o.iterations; ++i) {
    const std::string tag = std::to_string(i);
    const TensorId sums = kernels::add_track_normal_equations(g, "normal_equations" + tag, depth,
                                                              camera, poses, m, n, association(i));
    poses = kernels::add_track_solve(g, "solve" + tag, poses, sums, {});
  }
  g.output("poses", poses);
  g.output("sums", kernels::add_track_normal_equations(g, "assessment", depth, camera, poses, m, n,
                                                       association(o.iterations)));
  return g;
}

}  // namespace pvn3d::tracker
