// EstimatorOptions checked when the estimator is made, with messages that name the option (not
// the environment variable it overrides).
#include <gtest/gtest.h>

#include "host/model_file.h"
#include "pvn3d/pose_estimator.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

std::string error_of(const std::string& model, const EstimatorOptions& o) {
  try {
    PoseEstimator estimator(model, o);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(EstimatorOptions, AnUnknownDeviceNamesTheOptionNotTheEnvironment) {
  test::TempDir dir;
  save_model(make_random_model(NetworkConfig::tiny(), 1), dir.file("m.pvn3d"));
  EstimatorOptions o;
  o.device = "no-such-gpu";
  const std::string m = error_of(dir.file("m.pvn3d"), o);
  EXPECT_NE(m.find("EstimatorOptions::device='no-such-gpu' matches no Vulkan device"),
            std::string::npos)
      << m;
  EXPECT_EQ(m.find("PVN3D_DEVICE"), std::string::npos) << m;
}

TEST(EstimatorOptions, MorePointsThanTheModelSupportsAreRefused) {
  test::TempDir dir;
  Model model = make_random_model(NetworkConfig::tiny(), 1);
  model.input.normals = NormalsMode::kSampled;
  save_model(model, dir.file("m.pvn3d"));
  EstimatorOptions o;
  o.num_points = 30001;
  EXPECT_NE(error_of(dir.file("m.pvn3d"), o)
                .find("num_points = 30001 is more than the 30000 this model supports (normals "
                      "on the sampled points)"),
            std::string::npos)
      << error_of(dir.file("m.pvn3d"), o);
}

}  // namespace
}  // namespace pvn3d
