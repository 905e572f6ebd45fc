// Driver pinning for leak checkers (runtime/driver_pinning.h): without it the loader unloads the
// driver with the last instance; with it every module the instance brought in stays mapped.
// Each check runs in a fresh process (a death test), where no other context holds the driver.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "runtime/context.h"
#include "runtime/driver_pinning.h"

namespace pvn3d::test {
namespace {

std::vector<std::string> minus(const std::vector<std::string>& a,
                               const std::vector<std::string>& b) {
  std::vector<std::string> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

[[noreturn]] void finish(bool ok, const std::string& message) {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::fflush(stderr);
  std::_Exit(ok ? 0 : 1);
}

// Creates and destroys one context; returns the modules it loaded and those still mapped after.
struct ContextModules {
  std::vector<std::string> loaded, left_after;
};
ContextModules create_and_destroy(bool keep) {
  const std::vector<std::string> before = loaded_modules();
  ContextOptions options = ContextOptions::from_environment();
  options.keep_drivers_loaded = keep;
  options.validation = true;
  std::vector<std::string> during;
  {
    Context ctx(options);
    during = loaded_modules();
    if (ctx.validation_message_count() != 0) finish(false, ctx.validation_messages().front());
  }
  const std::vector<std::string> loaded = minus(during, before);
  const std::vector<std::string> after = loaded_modules();
  std::vector<std::string> left;
  std::set_intersection(loaded.begin(), loaded.end(), after.begin(), after.end(),
                        std::back_inserter(left));
  return {loaded, left};
}

void unpinned_driver_is_unloaded() {
  const ContextModules m = create_and_destroy(false);
  if (m.loaded.empty()) finish(false, "the context loaded no module (no driver?)");
  if (m.left_after.size() == m.loaded.size())
    finish(false, "every module stayed mapped without pinning: the test would prove nothing");
  finish(true, "unloaded: " + std::to_string(m.loaded.size() - m.left_after.size()) + " of " +
                   std::to_string(m.loaded.size()) + " modules");
}

void pinned_driver_stays_mapped() {
  const ContextModules m = create_and_destroy(true);
  if (m.loaded.empty()) finish(false, "the context loaded no module (no driver?)");
  for (const std::string& path : m.loaded)
    if (!std::binary_search(m.left_after.begin(), m.left_after.end(), path))
      finish(false, "unloaded although pinned: " + path);
  finish(true, "pinned: all " + std::to_string(m.loaded.size()) + " modules");
}

TEST(DriverPinningDeathTest, TheLoaderUnloadsAnUnpinnedDriver) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(unpinned_driver_is_unloaded(), ::testing::ExitedWithCode(0), "unloaded: [1-9]");
}

TEST(DriverPinningDeathTest, APinnedDriverStaysMappedAfterTheLastInstance) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(pinned_driver_stays_mapped(), ::testing::ExitedWithCode(0), "pinned: all [1-9]");
}

TEST(DriverPinning, LeakCheckedBuildsPinByDefault) {
  // PVN3D_KEEP_DRIVERS_LOADED unset in the test environment: the build decides.
  if (std::getenv("PVN3D_KEEP_DRIVERS_LOADED") == nullptr) {
    EXPECT_EQ(ContextOptions::from_environment().keep_drivers_loaded, leak_checked_build());
  }
  setenv("PVN3D_KEEP_DRIVERS_LOADED", "1", 1);
  EXPECT_TRUE(ContextOptions::from_environment().keep_drivers_loaded);
  setenv("PVN3D_KEEP_DRIVERS_LOADED", "0", 1);
  EXPECT_FALSE(ContextOptions::from_environment().keep_drivers_loaded);
  unsetenv("PVN3D_KEEP_DRIVERS_LOADED");
}

}  // namespace
}  // namespace pvn3d::test
