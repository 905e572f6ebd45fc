// The subcommands of `pvn3d`, one file each. Each takes its own name and the arguments after it
// (argv[0] = "estimate", ...), parses them with CLI11 (host/cli/cli_options.h: `pvn3d estimate
// --help` prints its usage) and returns the process exit status; errors are thrown as
// std::exception and printed by main. `pvn3d help` lists the commands in this order.
#pragma once

#include <string>

namespace pvn3d::cli {

struct Command {
  const char* name;
  const char* summary;  // one line, for `pvn3d help` and the command's own --help
  int (*run)(int argc, char** argv);
};

extern const Command kDevicesCommand;
extern const Command kSelfcheckCommand;
extern const Command kEstimateCommand;
extern const Command kInfoCommand;
extern const Command kMakeRandomModelCommand;
extern const Command kSynthCommand;
extern const Command kEvalCommand;
extern const Command kEvalMergeCommand;
extern const Command kTrackCommand;
extern const Command kObjectInfoCommand;
extern const Command kRunModelCommand;

// The footer of every command's --help: its exit statuses (0, 1, 2, and `extra` lines).
std::string exit_status_footer(const std::string& extra = "");

}  // namespace pvn3d::cli
