#include "tests/support/device_test.h"

#include <memory>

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
    options.validation = true;
    options.sync_validation = true;
    options.push_descriptors = push;
    // Sanitizer builds keep the drivers and the layer mapped (options.keep_drivers_loaded), so
    // that LeakSanitizer can attribute their leaks to them (tests/lsan.supp).
    slot = std::make_shared<Context>(options);
  }
  return *slot;
}

// Contexts are destroyed when the tests are done, before exit: the validation layer's own static
// objects are gone by the time static destructors run, and destroying an instance then crashes.
class ContextEnvironment : public ::testing::Environment {
 public:
  void TearDown() override {
    shared(false).reset();
    shared(true).reset();
  }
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

Context& context() {
  return make(true);
}
std::shared_ptr<Context> shared_context() {
  make(true);
  return shared(true);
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
