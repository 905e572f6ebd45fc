// The sanitizer stage's probe (tests/CMakeLists.txt, sanitizer.*): runs a small graph on the
// device with the validation layer on, then exits. With --leak it also leaks one allocation of
// ours on purpose, which LeakSanitizer must report by this file's function name even though the
// drivers stay mapped (runtime/driver_pinning.h) and their own memory stays reachable.
#include <cstring>
#include <iostream>
#include <vector>

#include "kernels/elementwise.h"
#include "runtime/context.h"
#include "tests/support/device_test.h"

namespace {

// Not static and not inlined, so that the leak report's stack names it.
[[gnu::noinline]] void leak_on_purpose() {
  volatile char* lost = new char[4096];
  lost[0] = 1;
  lost = nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  const bool leak = argc > 1 && std::strcmp(argv[1], "--leak") == 0;
  pvn3d::ContextOptions options = pvn3d::ContextOptions::from_environment();
  options.validation = true;
  size_t messages = 0;
  std::string device;
  {
    pvn3d::Context ctx(options);
    pvn3d::Graph g;
    pvn3d::TensorId a = g.input("a", pvn3d::f32({3, 5}));
    pvn3d::TensorId b = g.input("b", pvn3d::f32({3, 5}));
    g.output("sum", pvn3d::kernels::add_add(g, "sum", a, b));
    std::vector<float> ones(15, 1.0f), twos(15, 2.0f);
    const std::vector<float> sum =
        pvn3d::test::run_graph(ctx, g, {{"a", ones}, {"b", twos}}, "sum");
    for (float v : sum) {
      if (v != 3.0f) {
        std::cerr << "leak_probe: 1 + 2 gave " << v << "\n";
        return 1;
      }
    }
    messages = ctx.validation_message_count();
    device = ctx.info().name;
  }
  if (messages != 0) {
    std::cerr << "leak_probe: " << messages << " validation messages\n";
    return 1;
  }
  if (leak) leak_on_purpose();
  std::cout << "leak_probe: ran 1 + 2 on " << device << (leak ? ", leaked 4096 bytes" : "")
            << std::endl;
  return 0;
}
