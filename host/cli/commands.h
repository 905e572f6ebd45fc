// The pvn3d subcommands, one file each; main.cpp only dispatches.
#pragma once

#include <string>
#include <vector>

namespace pvn3d::cli {

using Args = std::vector<std::string>;  // the arguments after the subcommand

int devices(const Args& args);
int selfcheck(const Args& args);
int info(const Args& args);
int make_random_model(const Args& args);

}  // namespace pvn3d::cli
