#include "host/eval/kdtree.h"

#include <algorithm>
#include <limits>

namespace pvn3d {

namespace {
constexpr int32_t kLeafSize = 8;
}

KdTree::KdTree(std::vector<Eigen::Vector3d> points) : points_(std::move(points)) {
  if (!points_.empty()) build(0, static_cast<int32_t>(points_.size()), 0);
}

int32_t KdTree::build(int32_t begin, int32_t end, int depth) {
  const int32_t id = static_cast<int32_t>(nodes_.size());
  nodes_.push_back({begin, end, -1, -1, 0, 0});
  if (end - begin <= kLeafSize || depth > 60) return id;
  // Split the widest extent at the median.
  Eigen::Vector3d lo = points_[begin], hi = points_[begin];
  for (int32_t i = begin; i < end; ++i) {
    lo = lo.cwiseMin(points_[i]);
    hi = hi.cwiseMax(points_[i]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int32_t mid = begin + (end - begin) / 2;
  std::nth_element(
      points_.begin() + begin, points_.begin() + mid, points_.begin() + end,
      [axis](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a[axis] < b[axis]; });
  const double split = points_[mid][axis];
  const int32_t left = build(begin, mid, depth + 1);
  const int32_t right = build(mid, end, depth + 1);
  nodes_[id].left = left;
  nodes_[id].right = right;
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  return id;
}

double KdTree::nearest_squared(const Eigen::Vector3d& q) const {
  double best = std::numeric_limits<double>::infinity();
  if (!nodes_.empty()) search(0, q, best);
  return best;
}

void KdTree::search(int32_t id, const Eigen::Vector3d& q, double& best) const {
  const Node& n = nodes_[id];
  if (n.left < 0) {
    for (int32_t i = n.begin; i < n.end; ++i)
      best = std::min(best, (points_[i] - q).squaredNorm());
    return;
  }
  // Points left of the median are <= split, points right are >= split: visit the near side
  // first and the far side only if the splitting plane is closer than the best so far.
  const double diff = q[n.axis] - n.split;
  const int32_t near = diff < 0 ? n.left : n.right;
  const int32_t far = diff < 0 ? n.right : n.left;
  search(near, q, best);
  if (diff * diff < best) search(far, q, best);
}

}  // namespace pvn3d
