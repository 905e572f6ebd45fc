// The device every test runs on: one Context per test process with VK_LAYER_KHRONOS_validation
// (and synchronization validation) on. DeviceTest fails any test during which the layer reported
// a warning or an error.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "runtime/context.h"
#include "runtime/graph.h"

namespace pvn3d::test {

// The shared validated context (push descriptors where the device has them).
Context& context();
// The same context as a shared pointer (for PoseEstimator, which shares its device).
std::shared_ptr<Context> shared_context();
// A second validated context that uses descriptor pools instead of push descriptors.
Context& pool_context();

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
