#include "runtime/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <system_error>

namespace pvn3d {

std::string write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) return path.parent_path().string() + ": cannot create the folder: " + ec.message();
  // A name no other process or thread uses, in the same folder so that the rename is atomic.
  static std::atomic<uint64_t> serial{0};
  const std::filesystem::path tmp = path.string() + ".tmp." +
                                    std::to_string(static_cast<long long>(::getpid())) + "." +
                                    std::to_string(serial++);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) {
      std::filesystem::remove(tmp, ec);
      return tmp.string() + ": could not be written";
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::string why = path.string() + ": could not replace it: " + ec.message();
    std::filesystem::remove(tmp, ec);
    return why;
  }
  return "";
}

}  // namespace pvn3d
