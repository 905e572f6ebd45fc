// pvn3d: the command-line tool. Each subcommand lives in its own file (commands.h); this file
// only dispatches and prints the overview (`pvn3d help`).
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "host/cli/cli_options.h"
#include "host/cli/commands.h"

namespace pvn3d::cli {

std::string exit_status_footer(const std::string& extra) {
  return "exit status: 0 done, 1 an error (the message names the input and what is wrong),\n"
         "             2 a bad command line (the message names the option)" +
         extra;
}

}  // namespace pvn3d::cli

namespace {

using pvn3d::cli::Command;

const std::vector<const Command*>& all_commands() {
  using namespace pvn3d::cli;
  static const std::vector<const Command*> list = {
      &kDevicesCommand,         &kSelfcheckCommand,  &kEstimateCommand, &kInfoCommand,
      &kMakeRandomModelCommand, &kSynthCommand,      &kEvalCommand,     &kEvalMergeCommand,
      &kTrackCommand,           &kObjectInfoCommand, &kRunModelCommand};
  return list;
}

constexpr const char* kExitStatuses =
    "\n"
    "exit status (every command):\n"
    "  0  done\n"
    "  1  an error: a missing or malformed input (model, image, camera, dataset), no usable\n"
    "     Vulkan device, a device failure, an output that cannot be written; the message names\n"
    "     the input and what is wrong\n"
    "  2  a bad command line: an unknown command or option, a bad value, a missing or clashing\n"
    "     option; the message names the option\n"
    "  3  estimate only: the frame holds too little to estimate (fewer valid depth points than\n"
    "     the model needs); the poses file is still written, with \"usable\": false and the "
    "reason\n";

constexpr const char* kEnvironment =
    "\n"
    "environment:\n"
    "  PVN3D_DEVICE=<index|name>   choose the device (default: discrete > integrated > virtual > "
    "CPU)\n"
    "  PVN3D_VALIDATION=1          enable VK_LAYER_KHRONOS_validation and print its messages\n";

void print_overview(std::ostream& out) {
  out << "usage: pvn3d <command> [options]\n"
         "       pvn3d <command> --help   the command's options\n\ncommands:\n";
  for (const Command* c : all_commands()) {
    std::string name = c->name;
    name.resize(std::max<size_t>(name.size() + 1, 19), ' ');
    out << "  " << name << c->summary << "\n";
  }
  out << "  help [COMMAND]     this text, or the command's options\n"
      << kExitStatuses << kEnvironment;
}

const Command* find_command(const std::string& name) {
  for (const Command* c : all_commands())
    if (name == c->name) return c;
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pvn3d::cli;
  if (argc < 2) {
    print_overview(std::cerr);
    return kExitUsage;
  }
  const std::string cmd = argv[1];
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    if (argc == 2) {
      print_overview(std::cout);
      return kExitOk;
    }
    const Command* c = find_command(argv[2]);
    if (!c || argc > 3) {
      std::cerr << option_error_message("pvn3d help",
                                        "'" + std::string(argv[argc > 3 ? 3 : 2]) +
                                            (c ? "': unexpected argument" : "': unknown command"))
                << "\n";
      return kExitUsage;
    }
    char help[] = "--help";
    char* args[] = {argv[2], help, nullptr};
    return run_tool("pvn3d " + std::string(c->name), [&] { return c->run(2, args); });
  }
  const Command* c = find_command(cmd);
  if (!c) {
    std::cerr << "pvn3d: '" << cmd << "': unknown command\n\n";
    print_overview(std::cerr);
    return kExitUsage;
  }
  return run_tool("pvn3d " + cmd, [&] { return c->run(argc - 1, argv + 1); });
}
