#include "host/eval/confusion.h"

#include <map>
#include <set>
#include <utility>

namespace pvn3d {

std::vector<Confusion> count_confusions(const bop::Dataset& dataset,
                                        const std::vector<FramePredictions>& predictions,
                                        double fraction) {
  std::map<std::pair<int, int>, const bop::Frame*> frames;
  for (const auto& s : dataset.scenes())
    for (const auto& f : s.frames)
      frames[{f.scene_id, f.im_id}] = &f;
  std::map<int, size_t> instances;
  std::map<std::pair<int, int>, size_t> confused;
  for (const FramePredictions& fp : predictions) {
    const auto it = frames.find({fp.scene_id, fp.im_id});
    if (it == frames.end()) continue;
    for (const bop::GtInstance& g : it->second->gt) {
      ++instances[g.obj_id];
      const auto info = dataset.objects().find(g.obj_id);
      if (info == dataset.objects().end()) continue;
      const double reach = fraction * info->second.diameter_mm / 1000.0;
      const Eigen::Vector3d centre = g.t_m2c_mm / 1000.0;
      std::set<int> near;  // each other class once per instance
      for (const PosePrediction& p : fp.poses)
        if (p.obj_id != g.obj_id && (p.t - centre).norm() < reach) near.insert(p.obj_id);
      for (int b : near)
        ++confused[{g.obj_id, b}];
    }
  }
  std::vector<Confusion> out;
  for (const auto& [pair, n] : confused)
    out.push_back({pair.first, pair.second, instances[pair.first], n});
  return out;
}

}  // namespace pvn3d
