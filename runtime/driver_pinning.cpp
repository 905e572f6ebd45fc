#include "runtime/driver_pinning.h"

#include <dlfcn.h>
#include <link.h>

#include <algorithm>

namespace pvn3d {

bool leak_checked_build() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(leak_sanitizer)
  return true;
#else
  return false;
#endif
#else
  return false;
#endif
}

std::vector<std::string> loaded_modules() {
  std::vector<std::string> paths;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        // The main program and the vDSO have no file name (or not one dlopen can take).
        if (info->dlpi_name != nullptr && info->dlpi_name[0] == '/')
          static_cast<std::vector<std::string>*>(out)->push_back(info->dlpi_name);
        return 0;
      },
      &paths);
  std::sort(paths.begin(), paths.end());
  return paths;
}

DriverPinner::DriverPinner() : before_(loaded_modules()) {}

std::vector<std::string> DriverPinner::pin_new() const {
  std::vector<std::string> pinned;
  for (const std::string& path : loaded_modules()) {
    if (std::binary_search(before_.begin(), before_.end(), path)) continue;
    // RTLD_NOLOAD: only modules already mapped are touched, nothing new is loaded. The extra
    // reference is never released, which is the point.
    if (dlopen(path.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE) != nullptr)
      pinned.push_back(path);
  }
  return pinned;
}

}  // namespace pvn3d
