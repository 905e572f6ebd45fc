// pvn3d: the command-line tool. Each subcommand lives in its own file (commands.h).
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include "host/cli/commands.h"

namespace {

constexpr const char* kUsage =
    "usage: pvn3d <command> [options]\n"
    "\n"
    "commands:\n"
    "  devices             list the Vulkan devices and their limits; '*' marks the one pvn3d uses\n"
    "  selfcheck           run a small graph on the device and compare it with the CPU reference\n"
    "  info MODEL          print a model file's configuration, classes and keypoints\n"
    "  make-random-model   write a model file with random weights (--config tiny|full --out M)\n"
    "  help                this text\n"
    "\n"
    "environment:\n"
    "  PVN3D_DEVICE=<index|name>   choose the device (default: discrete > integrated > virtual > "
    "CPU)\n"
    "  PVN3D_VALIDATION=1          enable VK_LAYER_KHRONOS_validation and print its messages\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace pvn3d::cli;
  const std::map<std::string, int (*)(const Args&)> commands = {
      {"devices", devices},
      {"selfcheck", selfcheck},
      {"info", info},
      {"make-random-model", make_random_model},
  };
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    std::cout << kUsage;
    return 0;
  }
  auto it = commands.find(cmd);
  if (it == commands.end()) {
    std::cerr << "pvn3d: unknown command '" << cmd << "'\n\n" << kUsage;
    return 2;
  }
  try {
    return it->second(Args(argv + 2, argv + argc));
  } catch (const std::exception& e) {
    std::cerr << "pvn3d " << cmd << ": " << e.what() << "\n";
    return 1;
  }
}
