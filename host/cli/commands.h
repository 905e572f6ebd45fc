// The subcommands of `pvn3d` beyond devices/selfcheck, one file each. Each takes the arguments
// after its name and returns the process exit code; errors are thrown as std::exception.
#pragma once

namespace pvn3d::cli {

extern const char* const kSynthUsage;
extern const char* const kEvalUsage;
extern const char* const kObjectInfoUsage;

int synth_command(int argc, char** argv);
int eval_command(int argc, char** argv);
int object_info_command(int argc, char** argv);

}  // namespace pvn3d::cli
