// `pvn3d devices` and `pvn3d selfcheck`.
#include <cstdlib>
#include <iostream>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"
#include "host/selfcheck.h"
#include "runtime/context.h"
#include "runtime/error.h"

namespace pvn3d::cli {

namespace {

int devices_command(int argc, char** argv) {
  CLI::App app{kDevicesCommand.summary, "pvn3d devices"};
  configure_app(app,
                exit_status_footer(";\n             1 also when PVN3D_DEVICE matches no device"));
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  auto list = list_devices();
  uint32_t chosen = UINT32_MAX;
  std::string why_none;
  try {
    const char* sel = std::getenv("PVN3D_DEVICE");
    chosen = select_device(list, sel ? sel : "");
  } catch (const Error& e) {
    why_none = e.what();
  }
  for (const auto& d : list)
    std::cout << (d.index == chosen ? "* " : "  ") << describe_device(d) << "\n";
  if (!why_none.empty()) {
    std::cerr << "pvn3d devices: " << why_none << "\n";
    return kExitError;
  }
  return kExitOk;
}

int selfcheck_command(int argc, char** argv) {
  CLI::App app{kSelfcheckCommand.summary, "pvn3d selfcheck"};
  configure_app(app, exit_status_footer(
                         ";\n             1 also when the device result differs from the CPU"));
  if (const auto status = parse_command_line(app, argc, argv)) return *status;
  Context ctx;
  std::cout << "device: " << ctx.info().name << " (" << device_type_name(ctx.info().type) << ", "
            << ctx.info().driver_info << ")\n";
  auto r = run_self_check(ctx);
  std::cout << "graph: " << r.nodes << " nodes, " << r.dispatches << " dispatches, " << r.barriers
            << " barriers, activations planned " << r.planned_bytes << " B of " << r.naive_bytes
            << " B without reuse\n"
            << r.details << "\n"
            << "run: " << r.run_ms << " ms\n"
            << (r.passed ? "selfcheck PASSED" : "selfcheck FAILED") << "\n";
  return r.passed ? kExitOk : kExitError;
}

}  // namespace

const Command kDevicesCommand{
    "devices", "list the Vulkan devices and their limits; '*' marks the one pvn3d uses",
    devices_command};
const Command kSelfcheckCommand{
    "selfcheck", "run a small graph on the device and compare it with the CPU reference",
    selfcheck_command};

}  // namespace pvn3d::cli
