// The device every test runs on: one Context per test process with VK_LAYER_KHRONOS_validation
// (and synchronization validation) on. DeviceTest fails any test during which the layer reported
// a warning or an error.
//
// For driver vendors running the conformance suite on their device (docs: README, Tests):
// - the first test that opens the device prints "[device] NAME (TYPE), driver NAME INFO, Vulkan
//   VERSION, validation on|off" once per process;
// - PVN3D_DEVICE set to a device that does not exist stops the run at the start, once, with the
//   list of devices and exit status 1 (no test runs), instead of failing every test;
// - PVN3D_VALIDATION=0 runs without the validation layer (a bare driver); anything else, or
//   unset, keeps it on.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pvn3d/pose_estimator.h"
#include "runtime/context.h"
#include "runtime/graph.h"

namespace pvn3d::test {

// The shared validated context (push descriptors where the device has them).
Context& context();
// The same context as a shared pointer, and as the Device handle PoseEstimator shares.
std::shared_ptr<Context> shared_context();
Device shared_device();
// A second validated context that uses descriptor pools instead of push descriptors.
Context& pool_context();

// Destroys the shared contexts (gtest's global tear-down does; a program without gtest must, before
// exit: the validation layer's statics are gone by the time static destructors run).
void release_contexts();
// Whether the test contexts use the validation layer: on unless PVN3D_VALIDATION=0.
bool validation_enabled();
// The device line printed when the test context opens (see above).
std::string device_line(const Context& ctx);

// Adds a test failure for every validation message received so far by either context, then
// clears them. DeviceTest calls it after each test.
void check_validation_clean();

class DeviceTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  Context& ctx() { return context(); }
};

// Compiles `graph`, sets `inputs`, runs once and returns output `output`.
std::vector<float> run_graph(Context& ctx, const Graph& graph,
                             const std::map<std::string, std::vector<float>>& inputs,
                             const std::string& output);

}  // namespace pvn3d::test
