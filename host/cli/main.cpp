// pvn3d: the command-line tool. Each subcommand lives in its own file (commands.h); this file
// only dispatches and prints the usage.
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include "host/cli/commands.h"

namespace {

using Command = int (*)(int, char**);

constexpr const char* kEnvironment =
    "\n"
    "environment:\n"
    "  PVN3D_DEVICE=<index|name>   choose the device (default: discrete > integrated > virtual > "
    "CPU)\n"
    "  PVN3D_VALIDATION=1          enable VK_LAYER_KHRONOS_validation and print its messages\n";

void print_usage(std::ostream& out) {
  using namespace pvn3d::cli;
  out << "usage: pvn3d <command> [options]\n\ncommands:\n"
      << kDevicesUsage << kSelfcheckUsage << kEstimateUsage << kInfoUsage << kMakeRandomModelUsage
      << kSynthUsage << kEvalUsage << kEvalMergeUsage << kObjectInfoUsage
      << "  help\n      this text\n"
      << kEnvironment;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pvn3d::cli;
  const std::map<std::string, Command> commands = {
      {"devices", devices_command},
      {"selfcheck", selfcheck_command},
      {"estimate", estimate_command},
      {"info", info_command},
      {"make-random-model", make_random_model_command},
      {"synth", synth_command},
      {"eval", eval_command},
      {"eval-merge", eval_merge_command},
      {"object-info", object_info_command},
  };
  if (argc < 2) {
    print_usage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    print_usage(std::cout);
    return 0;
  }
  auto it = commands.find(cmd);
  if (it == commands.end()) {
    std::cerr << "pvn3d: unknown command '" << cmd << "'\n\n";
    print_usage(std::cerr);
    return 2;
  }
  try {
    return it->second(argc - 2, argv + 2);
  } catch (const std::exception& e) {
    std::cerr << "pvn3d " << cmd << ": " << e.what() << "\n";
    return 1;
  }
}
