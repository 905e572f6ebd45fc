// Keeping Vulkan drivers mapped for leak checkers.
//
// The Vulkan loader dlcloses every driver and layer when the last instance is destroyed. Memory a
// driver still holds in its own globals at that point (Mesa keeps its CPU-topology table and
// LLVM's JIT state there, never freed) then has no root left, so LeakSanitizer and valgrind report
// it as leaked from an "<unknown module>" that no suppression can name. Pinning the modules an
// instance brought in (RTLD_NODELETE) keeps those globals mapped until exit: the driver's memory
// stays reachable from them, and anything a checker still reports is attributable by name.
// Leak-checked builds pin by default (ContextOptions::keep_drivers_loaded); an application gains
// nothing from it and keeps the loader's behaviour.
#pragma once

#include <string>
#include <vector>

namespace pvn3d {

// True when this binary was compiled with AddressSanitizer or LeakSanitizer.
bool leak_checked_build();

// The paths of the shared objects mapped into the process now.
std::vector<std::string> loaded_modules();

// Remembers which modules are mapped at construction; pin_new() pins every module mapped since
// (the drivers, layers and their dependencies an instance loaded) and returns their paths.
class DriverPinner {
 public:
  DriverPinner();
  std::vector<std::string> pin_new() const;

 private:
  std::vector<std::string> before_;
};

}  // namespace pvn3d
