// The subcommands of `pvn3d`, one file each. Each takes the arguments after its name and returns
// the process exit code; errors are thrown as std::exception and printed by main. Each file also
// defines its usage lines, which `pvn3d help` prints in this order.
#pragma once

namespace pvn3d::cli {

extern const char* const kDevicesUsage;
extern const char* const kSelfcheckUsage;
extern const char* const kInfoUsage;
extern const char* const kMakeRandomModelUsage;
extern const char* const kEstimateUsage;
extern const char* const kSynthUsage;
extern const char* const kEvalUsage;
extern const char* const kEvalMergeUsage;
extern const char* const kObjectInfoUsage;

int devices_command(int argc, char** argv);
int selfcheck_command(int argc, char** argv);
int info_command(int argc, char** argv);
int make_random_model_command(int argc, char** argv);
int estimate_command(int argc, char** argv);
int synth_command(int argc, char** argv);
int eval_command(int argc, char** argv);
int eval_merge_command(int argc, char** argv);
int object_info_command(int argc, char** argv);

}  // namespace pvn3d::cli
