// An exact nearest-neighbour index over a fixed 3D point set, for ADD-S: the model points are
// indexed once per object and every query is exact (the same minimum as brute force).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace pvn3d {

class KdTree {
 public:
  KdTree() = default;
  explicit KdTree(std::vector<Eigen::Vector3d> points);

  size_t size() const { return points_.size(); }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  // The squared distance from q to the nearest indexed point; +infinity when empty.
  double nearest_squared(const Eigen::Vector3d& q) const;

 private:
  struct Node {
    int32_t begin = 0, end = 0;     // range of points_ (reordered) for a leaf
    int32_t left = -1, right = -1;  // children, -1 for a leaf
    int axis = 0;
    double split = 0;
  };
  int32_t build(int32_t begin, int32_t end, int depth);
  void search(int32_t node, const Eigen::Vector3d& q, double& best) const;

  std::vector<Eigen::Vector3d> points_;
  std::vector<Node> nodes_;
};

}  // namespace pvn3d
