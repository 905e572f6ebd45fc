#include "host/cli/output_paths.h"

#include "host/cli/cli_options.h"
#include "host/io/files.h"

namespace pvn3d::cli {

void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& o = outputs[i];
    for (size_t j = 0; j < i; ++j)
      if (same_file_path(o.path, outputs[j].path))
        throw UsageError(o.option, "'" + o.path + "' names the same file as " + outputs[j].option);
    for (const NamedPath& in : inputs)
      if (same_file_path(o.path, in.path))
        throw UsageError(o.option, "'" + o.path + "' names the input file of " + in.option);
  }
  for (const NamedPath& o : outputs)
    check_output_file(o.path, o.option);
}

}  // namespace pvn3d::cli
