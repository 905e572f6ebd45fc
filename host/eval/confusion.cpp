#include "host/eval/confusion.h"

#include <set>

#include "host/eval/evaluator.h"

namespace pvn3d {

void ConfusionTally::add(const ConfusionTally& other) {
  for (const auto& [id, n] : other.instances)
    instances[id] += n;
  for (const auto& [pair, n] : other.confused)
    confused[pair] += n;
}

std::vector<Confusion> ConfusionTally::list() const {
  std::vector<Confusion> out;
  for (const auto& [pair, n] : confused) {
    const auto it = instances.find(pair.first);
    out.push_back({pair.first, pair.second, it == instances.end() ? 0 : it->second, n});
  }
  return out;
}

ConfusionTally frame_confusions(const bop::Frame& frame, const std::vector<PosePrediction>& poses,
                                const std::map<int, bop::ObjectInfo>& objects, double fraction) {
  ConfusionTally t;
  for (const bop::GtInstance& g : frame.gt) {
    ++t.instances[g.obj_id];
    const auto info = objects.find(g.obj_id);
    if (info == objects.end()) continue;
    const double reach = fraction * info->second.diameter_mm / 1000.0;
    const Eigen::Vector3d centre = g.t_m2c_mm / 1000.0;
    std::set<int> near;  // each other class once per instance
    for (const PosePrediction& p : poses)
      if (p.obj_id != g.obj_id && (p.t - centre).norm() < reach) near.insert(p.obj_id);
    for (int b : near)
      ++t.confused[{g.obj_id, b}];
  }
  return t;
}

std::vector<Confusion> count_confusions(const bop::Dataset& dataset,
                                        const std::vector<FramePredictions>& predictions,
                                        double fraction) {
  std::map<std::pair<int, int>, const bop::Frame*> frames;
  for (const auto& s : dataset.scenes())
    for (const auto& f : s.frames)
      frames[{f.scene_id, f.im_id}] = &f;
  ConfusionTally total;
  for (const FramePredictions& fp : predictions) {
    const auto it = frames.find({fp.scene_id, fp.im_id});
    if (it == frames.end()) continue;
    total.add(frame_confusions(*it->second, fp.poses, dataset.objects(), fraction));
  }
  return total.list();
}

}  // namespace pvn3d
