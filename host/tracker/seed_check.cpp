#include "host/tracker/seed_check.h"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

namespace pvn3d::tracker {

std::vector<SeedObject> checked_seed(const FrameResult& detection,
                                     const std::vector<std::string>& classes,
                                     const std::vector<bool>& has_model, int max_objects) {
  std::vector<SeedObject> out;
  if (!detection.usable) return out;
  if (static_cast<int>(detection.objects.size()) > max_objects)
    throw std::invalid_argument(
        "the detection has " + std::to_string(detection.objects.size()) +
        " objects, more than the tracker's max_objects = " + std::to_string(max_objects));
  const int n_classes = static_cast<int>(classes.size());
  for (size_t i = 0; i < detection.objects.size(); ++i) {
    const ObjectPose& o = detection.objects[i];
    const std::string what = "detection object " + std::to_string(i) + " (class " +
                             std::to_string(o.class_id) + " '" + o.class_name + "')";
    if (o.class_id < 1 || o.class_id >= n_classes)
      throw std::invalid_argument(what + ": the tracker's model has classes 1.." +
                                  std::to_string(n_classes - 1) +
                                  " (is it a detection of another model?)");
    if (o.class_name != classes[o.class_id])
      throw std::invalid_argument(what + ": the tracker's model calls class " +
                                  std::to_string(o.class_id) + " '" + classes[o.class_id] +
                                  "' (is it a detection of another model?)");
    if (o.instance < 0) throw std::invalid_argument(what + ": negative instance");
    if (!has_model[o.class_id])
      throw std::invalid_argument(what + ": the tracker has no model points for this class");
    SeedObject s;
    s.class_id = o.class_id;
    s.instance = o.instance;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        s.rotation(r, c) = o.rotation[r][c];
      s.translation[r] = o.translation[r];
    }
    if (!s.rotation.allFinite() || !s.translation.allFinite())
      throw std::invalid_argument(what + ": the pose is not finite");
    // Poses from the estimator are rotations to float precision; anything far off is not a pose.
    const double orthogonality =
        (s.rotation * s.rotation.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (orthogonality > 1e-3 || std::abs(s.rotation.determinant() - 1) > 1e-3)
      throw std::invalid_argument(what + ": the rotation is not a rotation (R R^T - I up to " +
                                  std::to_string(orthogonality) + ", det " +
                                  std::to_string(s.rotation.determinant()) + ")");
    out.push_back(s);
  }
  return out;
}

}  // namespace pvn3d::tracker
