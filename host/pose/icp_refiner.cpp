#include "host/pose/icp_refiner.h"

#include <algorithm>
#include <stdexcept>

#include "kernels/icp.h"

namespace pvn3d::pose {

IcpRefiner::IcpRefiner(Context& ctx, const std::vector<std::vector<Eigen::Vector3f>>& model_points,
                       int num_points, int per_class, IcpOptions options)
    : options_(options),
      classes_(static_cast<int>(model_points.size())),
      per_class_(per_class),
      points_(num_points) {
  if (classes_ < 2) throw std::invalid_argument("ICP needs model points for at least one class");
  if (options.iterations < 1 || options.iterations > 100)
    throw std::invalid_argument("ICP iterations must be in 1..100");
  if (!(options.max_distance > 0)) throw std::invalid_argument("ICP max_distance must be > 0");
  size_t most = 1;
  for (const auto& m : model_points)
    most = std::max(most, m.size());
  std::vector<float> model(classes_ * most * 4, 0.0f);
  std::vector<int32_t> counts(classes_, 0);
  for (int c = 1; c < classes_; ++c) {
    counts[c] = static_cast<int32_t>(model_points[c].size());
    for (size_t i = 0; i < model_points[c].size(); ++i)
      for (int d = 0; d < 3; ++d)
        model[(c * most + i) * 4 + d] = model_points[c][i][d];
  }
  has_model_.assign(classes_, false);
  for (int c = 1; c < classes_; ++c)
    has_model_[c] = !model_points[c].empty();

  const int64_t slots = int64_t{classes_} * per_class_;
  Graph g;
  auto t = kernels::add_icp_correspond(
      g, "icp", g.input("points", f32({num_points, 4})), g.input("offsets", i32({slots + 1})),
      g.input("poses", f32({slots, kernels::kIcpPoseWords})),
      g.constant("model", TensorDesc{Shape{classes_, static_cast<int64_t>(most), 4}, DType::kF32},
                 std::vector<std::byte>(
                     reinterpret_cast<const std::byte*>(model.data()),
                     reinterpret_cast<const std::byte*>(model.data()) + model.size() * 4)),
      g.constant("counts", Shape{classes_}, counts), per_class);
  g.output("sums", t.sums);
  plan_ = std::make_unique<Plan>(ctx, std::move(g));
}

IcpRefiner::~IcpRefiner() = default;

void IcpRefiner::warm_up() {
  const int slots = classes_ * per_class_;
  plan_->set_input("points", std::vector<float>(static_cast<size_t>(points_) * 4, 0.0f));
  plan_->set_input("offsets", std::vector<int32_t>(static_cast<size_t>(slots) + 1, 0));
  plan_->set_input("poses",
                   std::vector<float>(static_cast<size_t>(slots) * kernels::kIcpPoseWords, 0.0f));
  plan_->run();
}

void IcpRefiner::refine(const InstancePoints& points, std::vector<InstancePose>& poses) {
  const int slots = classes_ * per_class_;
  if (points.per_class != per_class_ || static_cast<int>(points.offsets.size()) != slots + 1 ||
      static_cast<int>(points.points.size()) != points_ * 4)
    throw std::invalid_argument("the instance points do not come from a matching PostProcessor");
  plan_->set_input("points", points.points);
  plan_->set_input("offsets", points.offsets);
  std::vector<float> pose_words(slots * kernels::kIcpPoseWords, 0.0f);
  std::vector<float> sums(slots * kernels::kIcpSumWords);
  std::vector<InstancePose*> by_slot(slots, nullptr);
  for (InstancePose& p : poses) {
    const int s = p.class_id * per_class_ + p.instance;
    if (p.class_id > 0 && p.class_id < classes_ && has_model_[p.class_id] && s < slots)
      by_slot[s] = &p;
  }
  for (int it = 0; it < options_.iterations; ++it) {
    for (int s = 0; s < slots; ++s) {
      float* w = &pose_words[s * kernels::kIcpPoseWords];
      w[13] = 0;
      if (!by_slot[s]) continue;
      const RigidTransform& t = by_slot[s]->pose;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
          w[3 * i + j] = static_cast<float>(t.rotation(i, j));
        w[9 + i] = static_cast<float>(t.translation[i]);
      }
      w[12] = options_.max_distance;
      w[13] = 1;
    }
    plan_->set_input("poses", pose_words);
    plan_->run();
    plan_->read_output("sums", sums);
    for (int s = 0; s < slots; ++s) {
      if (!by_slot[s]) continue;
      const float* v = &sums[s * kernels::kIcpSumWords];
      if (v[0] < 3) continue;  // too few pairs: keep the pose
      CorrespondenceSums c;
      c.count = v[0];
      c.sum_a = Eigen::Vector3d(v[1], v[2], v[3]);
      c.sum_b = Eigen::Vector3d(v[4], v[5], v[6]);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          c.sum_ab(i, j) = v[7 + 3 * i + j];
      // The sums are relative to the current translation t: b = q - t.
      RigidTransform next = fit_rigid(c);
      next.translation += by_slot[s]->pose.translation;
      by_slot[s]->pose = next;
    }
  }
}

}  // namespace pvn3d::pose
