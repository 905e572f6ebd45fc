// pvn3d: the command-line tool. `pvn3d devices` lists the Vulkan devices and the limits that
// matter to us; `pvn3d selfcheck` runs a small graph on the chosen device against the CPU; the
// evaluation commands (synth, eval, object-info) live in their own files (commands.h).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "host/cli/commands.h"
#include "host/selfcheck.h"
#include "runtime/context.h"
#include "runtime/error.h"

namespace {

constexpr const char* kUsage =
    "usage: pvn3d <command>\n"
    "\n"
    "commands:\n"
    "  devices     list the Vulkan devices and their limits; '*' marks the one pvn3d would use\n"
    "  selfcheck   run a small graph on the device and compare it with the CPU reference\n"
    "  help        this text\n";

constexpr const char* kEnvironment =
    "\n"
    "environment:\n"
    "  PVN3D_DEVICE=<index|name>   choose the device (default: discrete > integrated > virtual > "
    "CPU)\n"
    "  PVN3D_VALIDATION=1          enable VK_LAYER_KHRONOS_validation and print its messages\n";

void print_usage(std::ostream& out) {
  out << kUsage << pvn3d::cli::kSynthUsage << pvn3d::cli::kEvalUsage << pvn3d::cli::kObjectInfoUsage
      << kEnvironment;
}

int devices() {
  auto list = pvn3d::list_devices();
  uint32_t chosen = UINT32_MAX;
  std::string why_none;
  try {
    const char* sel = std::getenv("PVN3D_DEVICE");
    chosen = pvn3d::select_device(list, sel ? sel : "");
  } catch (const pvn3d::Error& e) {
    why_none = e.what();
  }
  for (const auto& d : list) {
    std::cout << (d.index == chosen ? "* " : "  ") << pvn3d::describe_device(d) << "\n";
  }
  if (!why_none.empty()) {
    std::cerr << "pvn3d: " << why_none << "\n";
    return 1;
  }
  return 0;
}

int selfcheck() {
  pvn3d::Context ctx;
  std::cout << "device: " << ctx.info().name << " (" << pvn3d::device_type_name(ctx.info().type)
            << ", " << ctx.info().driver_info << ")\n";
  auto r = pvn3d::run_self_check(ctx);
  std::cout << "graph: " << r.nodes << " nodes, " << r.dispatches << " dispatches, " << r.barriers
            << " barriers, activations planned " << r.planned_bytes << " B of " << r.naive_bytes
            << " B without reuse\n"
            << r.details << "\n"
            << "run: " << r.run_ms << " ms\n"
            << (r.passed ? "selfcheck PASSED" : "selfcheck FAILED") << "\n";
  return r.passed ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "devices") return devices();
    if (cmd == "selfcheck") return selfcheck();
    if (cmd == "synth") return pvn3d::cli::synth_command(argc - 2, argv + 2);
    if (cmd == "eval") return pvn3d::cli::eval_command(argc - 2, argv + 2);
    if (cmd == "object-info") return pvn3d::cli::object_info_command(argc - 2, argv + 2);
    if (cmd == "help" || cmd == "--help" || cmd == "-h") {
      print_usage(std::cout);
      return 0;
    }
    std::cerr << "pvn3d: unknown command '" << cmd << "'\n\n";
    print_usage(std::cerr);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pvn3d: " << e.what() << "\n";
    return 1;
  }
}
