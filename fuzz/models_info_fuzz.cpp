// libFuzzer target: BOP's models_info.json reader. Refusals are std::runtime_error naming the
// file and field; anything else, or a crash, is a bug.
#include <stdexcept>

#include "fuzz/file_fuzz_util.h"
#include "host/eval/bop_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = pvn3d::fuzz::work_dir() / "models_info.json";
  pvn3d::fuzz::write_bytes(path, data, size);
  try {
    pvn3d::bop::read_models_info(path.string());
  } catch (const std::runtime_error&) {
  }
  return 0;
}
