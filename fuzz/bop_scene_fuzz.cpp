// libFuzzer target: the BOP scene reader (scene_camera.json, scene_gt.json, scene_gt_info.json).
// The input is split at "\n====\n" into those three files (missing parts: file absent). Refusals
// are std::runtime_error naming the file and field; anything else, or a crash, is a bug.
#include <cstring>
#include <stdexcept>
#include <string_view>

#include "fuzz/file_fuzz_util.h"
#include "host/eval/bop_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = pvn3d::fuzz::work_dir() / "scene";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const char* names[] = {"scene_camera.json", "scene_gt.json", "scene_gt_info.json"};
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string_view sep = "\n====\n";
  size_t begin = 0;
  for (int part = 0; part < 3 && begin <= text.size(); ++part) {
    size_t end = text.find(sep, begin);
    if (end == std::string_view::npos) end = text.size();
    pvn3d::fuzz::write_bytes(dir / names[part], data + begin, end - begin);
    begin = end + sep.size();
  }
  try {
    pvn3d::bop::read_scene(dir.string(), 1);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
