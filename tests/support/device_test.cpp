#include "tests/support/device_test.h"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "host/estimator/device_handle.h"
#include "runtime/plan.h"

namespace pvn3d::test {

namespace {

std::shared_ptr<Context>& shared(bool push) {
  static std::shared_ptr<Context> with_push, with_pool;
  return push ? with_push : with_pool;
}

Context& make(bool push) {
  auto& slot = shared(push);
  if (!slot) {
    ContextOptions options = ContextOptions::from_environment();
    options.validation = validation_enabled();
    options.sync_validation = validation_enabled();
    options.push_descriptors = push;
    // Sanitizer builds keep the drivers and the layer mapped (options.keep_drivers_loaded), so
    // that LeakSanitizer can attribute their leaks to them (tests/lsan.supp).
    slot = std::make_shared<Context>(options);
    static bool printed = false;
    if (!printed) {
      std::printf("[device] %s\n", device_line(*slot).c_str());
      std::fflush(stdout);
      printed = true;
    }
  }
  return *slot;
}

// Contexts are destroyed when the tests are done, before exit: the validation layer's own static
// objects are gone by the time static destructors run, and destroying an instance then crashes.
class ContextEnvironment : public ::testing::Environment {
 public:
  // A device chosen by PVN3D_DEVICE is opened before any test: when it does not exist (or the
  // validation layer is missing), the run stops here, once, with exit status 1, instead of
  // failing every test with the same message. Without PVN3D_DEVICE
  // nothing is opened here, so the tests that need no device run on a machine without one.
  void SetUp() override {
    const char* selector = std::getenv("PVN3D_DEVICE");
    if (!selector || !*selector) return;
    try {
      context();
    } catch (const std::exception& e) {
      // Exit rather than fail: gtest would still list every test as skipped, one by one.
      std::fprintf(stderr,
                   "cannot open the device PVN3D_DEVICE='%s' selects: %s\nno test was run\n",
                   selector, e.what());
      std::exit(1);
    }
  }
  void TearDown() override { release_contexts(); }
};
[[maybe_unused]] ::testing::Environment* const context_environment =
    ::testing::AddGlobalTestEnvironment(new ContextEnvironment);

void drain(std::shared_ptr<Context>& c) {
  if (!c) return;
  for (const std::string& m : c->validation_messages())
    ADD_FAILURE() << m;
  c->clear_validation_messages();
}

}  // namespace

void release_contexts() {
  shared(false).reset();
  shared(true).reset();
}

bool validation_enabled() {
  const char* v = std::getenv("PVN3D_VALIDATION");
  return !(v && std::string(v) == "0");
}

std::string device_line(const Context& ctx) {
  const DeviceInfo& d = ctx.info();
  return d.name + " (" + device_type_name(d.type) + "), driver " + d.driver_name + " " +
         d.driver_info + ", Vulkan " + api_version_string(d.api_version) + ", validation " +
         (validation_enabled() ? "on" : "off (PVN3D_VALIDATION=0)");
}

Context& context() {
  return make(true);
}
std::shared_ptr<Context> shared_context() {
  make(true);
  return shared(true);
}
Device shared_device() {
  return device_from_context(shared_context());
}
Context& pool_context() {
  return make(false);
}

void check_validation_clean() {
  drain(shared(true));
  drain(shared(false));
}

void DeviceTest::SetUp() {
  context();
  check_validation_clean();
}

void DeviceTest::TearDown() {
  check_validation_clean();
}

std::vector<float> run_graph(Context& ctx, const Graph& graph,
                             const std::map<std::string, std::vector<float>>& inputs,
                             const std::string& output) {
  Plan plan(ctx, graph);
  for (const auto& [name, values] : inputs)
    plan.set_input(name, values);
  plan.run();
  return plan.output(output);
}

}  // namespace pvn3d::test
