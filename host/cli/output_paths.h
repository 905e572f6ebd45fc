// The outputs of a command, checked before any of its work: each can be written as a file
// (host/io/files.h check_output_file: its folder exists and is writable, it is not a folder or a
// device), and no output names the same file as another output or as an input. A command that
// ran every frame and then found its output folder missing lost all of that work.
#pragma once

#include <string>
#include <vector>

namespace pvn3d::cli {

struct NamedPath {
  std::string option;  // "--out"
  std::string path;
};

// Throws FileError for an output that cannot be written, UsageError for two that clash.
void check_outputs(const std::vector<NamedPath>& outputs,
                   const std::vector<NamedPath>& inputs = {});

}  // namespace pvn3d::cli
