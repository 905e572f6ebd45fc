// How many converged centre votes a cluster needs to become an instance in multi-instance mode.
// The official code has one instance per class; a fixed threshold (30 votes) suited 12288 points
// but dropped objects at 1024, where a small object far away gets 10-20 votes. The default
// scales with the points sampled: kVotesPer1024Points per 1024 sampled points (36 at the official
// 12288, near the old 30), at least kMinInstanceVotes. The object's expected number of points then
// decides, per pose: the pose confidence's support feature (host/estimator/pose_confidence.h)
// weighs the instance's points against what its visible size should give, so a small cluster of
// stray votes is not reported while a small object far away is.
#pragma once

#include <algorithm>
#include <cmath>

namespace pvn3d {

constexpr double kVotesPer1024Points = 3;
constexpr int kMinInstanceVotes = 3;

// `requested` > 0 is used as given; 0 picks the default for `num_points` sampled points.
inline int instance_vote_threshold(int requested, int num_points) {
  if (requested > 0) return requested;
  return std::max(kMinInstanceVotes,
                  static_cast<int>(std::lround(kVotesPer1024Points * num_points / 1024.0)));
}

}  // namespace pvn3d
