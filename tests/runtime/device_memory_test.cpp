// Device memory: every buffer is counted against its context's limit, and a plan (or a pose
// estimator) that cannot fit is refused before it allocates anything, with a message that says
// how much it needs and how much there is.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>

#include "host/model_file.h"
#include "kernels/elementwise.h"
#include "pvn3d/pose_estimator.h"
#include "runtime/buffer.h"
#include "runtime/error.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"

namespace pvn3d::test {
namespace {

ContextOptions limited(uint64_t bytes) {
  ContextOptions o = ContextOptions::from_environment();
  o.validation = true;
  o.device_memory_limit = bytes;
  return o;
}

TEST_F(DeviceTest, BuffersAreCountedWhileTheyLive) {
  const uint64_t before = ctx().device_memory_in_use();
  {
    Buffer b(ctx(), 3 << 20, kTensorBufferUsage, MemoryUse::kDevice, "counted");
    EXPECT_GE(ctx().device_memory_in_use(), before + (3u << 20));
    Buffer moved = std::move(b);
    EXPECT_GE(ctx().device_memory_in_use(), before + (3u << 20));
  }
  EXPECT_EQ(ctx().device_memory_in_use(), before);
}

TEST_F(DeviceTest, APlanThatDoesNotFitIsRefusedBeforeAllocating) {
  Context small(limited(1 << 20));
  Graph g;
  // Input and output, 1 MiB each, both alive to the end: 2 MiB of activations, and 2 MiB of
  // host-visible staging to copy them in and out.
  TensorId x = g.input("x", f32({256, 1024}));
  g.output("y", kernels::add_relu(g, "relu", x));
  try {
    Plan plan(small, g);
    FAIL() << "a 2 MiB plan was accepted under a 1 MiB limit";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(
        m.find("needs 4 MiB of device memory (activations 2 MiB, constants 0 MiB, staging 2 MiB)"),
        std::string::npos)
        << m;
    EXPECT_NE(m.find("left of 1 MiB"), std::string::npos) << m;
  }
  EXPECT_EQ(small.device_memory_in_use(), 0u);
  for (const std::string& m : small.validation_messages())
    ADD_FAILURE() << m;
}

TEST_F(DeviceTest, AnEstimatorThatDoesNotFitFailsAtCreation) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("pvn3d_memory_test_" + std::to_string(::getpid()) + ".pvn3d");
  save_model(make_random_model(NetworkConfig::tiny(), 3), path.string());
  auto device = open_device("", true, 1 << 20);
  try {
    PoseEstimator est(path.string(), {}, device);
    FAIL() << "the tiny model was accepted under a 1 MiB limit";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("of device memory"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace pvn3d::test
