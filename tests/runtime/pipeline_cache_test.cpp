// The pipeline cache file (runtime/pipeline_cache_file.h): what is written is read back for the
// same device only, anything damaged or foreign is refused with the reason before the driver
// sees it, and a Context saves its driver cache on destruction and loads it on the next start.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "kernels/elementwise.h"
#include "runtime/context.h"
#include "runtime/pipeline.h"
#include "runtime/pipeline_cache_file.h"
#include "runtime/plan.h"
#include "tests/support/device_test.h"
#include "tests/support/temp_dir.h"

namespace pvn3d::test {
namespace {

// A device as pipeline_cache_file.h sees it, and cache data whose Vulkan header names it.
DeviceInfo fake_device() {
  DeviceInfo info;
  info.vendor_id = 0x10de;
  info.device_id = 0x2330;
  info.driver_version = 0x9b1c4000;
  for (size_t i = 0; i < info.pipeline_cache_uuid.size(); ++i)
    info.pipeline_cache_uuid[i] = static_cast<uint8_t>(i * 17 + 3);
  return info;
}

std::vector<uint8_t> cache_data_for(const DeviceInfo& info, size_t payload) {
  std::vector<uint8_t> d(32 + payload);
  const uint32_t header[4] = {32, VK_PIPELINE_CACHE_HEADER_VERSION_ONE, info.vendor_id,
                              info.device_id};
  std::memcpy(d.data(), header, sizeof header);
  std::memcpy(d.data() + 16, info.pipeline_cache_uuid.data(), VK_UUID_SIZE);
  for (size_t i = 0; i < payload; ++i)
    d[32 + i] = static_cast<uint8_t>(i * 7);
  return d;
}

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

TEST(PipelineCacheFile, NameIdentifiesDeviceDriverAndUuid) {
  // The UUID bytes 3 + 17 i (mod 256), i = 0 .. 15, in hex.
  EXPECT_EQ(pipeline_cache_file_name(fake_device()),
            "pipelines-10de-2330-9b1c4000-031425364758697a8b9cadbecfe0f102.bin");
}

TEST(PipelineCacheFile, WhatIsWrittenIsReadBackForTheSameDevice) {
  TempDir dir;
  const DeviceInfo info = fake_device();
  const auto data = cache_data_for(info, 1000);
  const std::string path = dir.file("sub/folder/cache.bin");  // folders are created
  ASSERT_EQ(write_pipeline_cache(path, data), "");
  const PipelineCacheData back = read_pipeline_cache(path, info);
  EXPECT_EQ(back.refused, "");
  EXPECT_EQ(back.data, data);
  EXPECT_EQ(file_bytes(path).size(), data.size() + 24);  // magic, size, checksum
}

TEST(PipelineCacheFile, AMissingFileIsNoCacheAndNoError) {
  TempDir dir;
  const PipelineCacheData back = read_pipeline_cache(dir.file("none.bin"), fake_device());
  EXPECT_TRUE(back.data.empty());
  EXPECT_EQ(back.refused, "");
}

TEST(PipelineCacheFile, DamagedOrForeignFilesAreRefusedWithTheReason) {
  TempDir dir;
  const DeviceInfo info = fake_device();
  const std::string path = dir.file("cache.bin");
  ASSERT_EQ(write_pipeline_cache(path, cache_data_for(info, 64)), "");
  const std::vector<uint8_t> good = file_bytes(path);
  struct Case {
    const char* what;
    std::vector<uint8_t> bytes;
    DeviceInfo device;
    const char* reason;
  };
  std::vector<Case> cases;
  auto flipped = good;
  flipped[24 + 40] ^= 1;  // one bit of the driver's data
  cases.push_back({"flipped bit", flipped, info, "checksum mismatch"});
  cases.push_back({"truncated", {good.begin(), good.end() - 5}, info, "truncated"});
  cases.push_back({"short", {good.begin(), good.begin() + 10}, info, "size 10 is outside"});
  auto magic = good;
  magic[0] = 'X';
  cases.push_back({"other magic", magic, info, "not a pvn3d-vk pipeline cache file"});
  DeviceInfo other_device = info;
  other_device.device_id = 0x1234;
  cases.push_back({"other device", good, other_device, "written for another device"});
  DeviceInfo other_driver = info;
  other_driver.pipeline_cache_uuid[5] ^= 0xff;
  cases.push_back({"other driver", good, other_driver, "another driver build"});
  for (const Case& c : cases) {
    write_bytes(path, c.bytes);
    const PipelineCacheData back = read_pipeline_cache(path, c.device);
    EXPECT_TRUE(back.data.empty()) << c.what;
    EXPECT_NE(back.refused.find(c.reason), std::string::npos) << c.what << ": " << back.refused;
    EXPECT_NE(back.refused.find(path), std::string::npos) << c.what << ": names the file";
  }
  std::filesystem::create_directories(dir.file("folder.bin"));
  EXPECT_NE(read_pipeline_cache(dir.file("folder.bin"), info).refused.find("not a regular file"),
            std::string::npos);
}

TEST(PipelineCacheFile, AnUnwritableFolderIsAReasonNotAnException) {
  TempDir dir;
  write_bytes(dir.file("file"), {1, 2, 3});
  const std::string why = write_pipeline_cache(dir.file("file/cache.bin"), {});
  EXPECT_NE(why.find("cannot create the folder"), std::string::npos) << why;
}

// One pipeline through a plan: a Context's cache is then unsaved until it is destroyed.
void run_one_op(Context& ctx) {
  Graph g;
  g.output("y", kernels::add_relu(g, "relu", g.input("x", f32({3, 5}))));
  Plan plan(ctx, g);
  plan.set_input("x", std::vector<float>(15, -1.0f));
  plan.run();
  EXPECT_EQ(plan.output("y"), std::vector<float>(15, 0.0f));
}

TEST_F(DeviceTest, AContextSavesItsDriverCacheAndTheNextOneLoadsIt) {
  TempDir dir;
  ContextOptions options = ContextOptions::from_environment();
  options.validation = true;
  options.pipeline_cache_dir = dir.path();
  const std::filesystem::path file = dir.path() / pipeline_cache_file_name(ctx().info());
  {
    Context first(options);
    EXPECT_EQ(first.pipelines().file(), file);
    EXPECT_EQ(first.pipelines().loaded_bytes(), 0u);
    run_one_op(first);
    for (const std::string& m : first.validation_messages())
      ADD_FAILURE() << m;
  }
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  const PipelineCacheData saved = read_pipeline_cache(file, ctx().info());
  ASSERT_EQ(saved.refused, "");
  ASSERT_GE(saved.data.size(), 32u);  // at least Vulkan's header, naming this device
  {
    Context second(options);
    EXPECT_EQ(second.pipelines().loaded_bytes(), saved.data.size());
    EXPECT_EQ(second.pipelines().last_error(), "");
    run_one_op(second);
    for (const std::string& m : second.validation_messages())
      ADD_FAILURE() << m;
  }
  // A damaged file is refused, the Context still works and replaces it with a good one.
  auto bytes = file_bytes(file.string());
  bytes.back() ^= 0x5a;
  write_bytes(file.string(), bytes);
  {
    Context third(options);
    EXPECT_EQ(third.pipelines().loaded_bytes(), 0u);
    EXPECT_NE(third.pipelines().last_error().find("checksum mismatch"), std::string::npos)
        << third.pipelines().last_error();
    run_one_op(third);
    EXPECT_EQ(third.pipelines().save(), "");
  }
  EXPECT_EQ(read_pipeline_cache(file, ctx().info()).refused, "");
}

TEST(PipelineCacheFile, TheEnvironmentChoosesTheFolder) {
  // from_environment reads PVN3D_PIPELINE_CACHE_DIR, then XDG_CACHE_HOME, then HOME.
  const char* saved[3] = {std::getenv("PVN3D_PIPELINE_CACHE_DIR"), std::getenv("XDG_CACHE_HOME"),
                          std::getenv("HOME")};
  const std::string keep[3] = {saved[0] ? saved[0] : "", saved[1] ? saved[1] : "",
                               saved[2] ? saved[2] : ""};
  setenv("PVN3D_PIPELINE_CACHE_DIR", "/own", 1);
  setenv("XDG_CACHE_HOME", "/xdg", 1);
  setenv("HOME", "/home/u", 1);
  EXPECT_EQ(ContextOptions::from_environment().pipeline_cache_dir, "/own");
  setenv("PVN3D_PIPELINE_CACHE_DIR", "off", 1);
  EXPECT_EQ(ContextOptions::from_environment().pipeline_cache_dir, "");
  unsetenv("PVN3D_PIPELINE_CACHE_DIR");
  EXPECT_EQ(ContextOptions::from_environment().pipeline_cache_dir, "/xdg/pvn3d-vk");
  unsetenv("XDG_CACHE_HOME");
  EXPECT_EQ(ContextOptions::from_environment().pipeline_cache_dir, "/home/u/.cache/pvn3d-vk");
  const char* names[3] = {"PVN3D_PIPELINE_CACHE_DIR", "XDG_CACHE_HOME", "HOME"};
  for (int i = 0; i < 3; ++i) {
    if (saved[i]) {
      setenv(names[i], keep[i].c_str(), 1);
    } else {
      unsetenv(names[i]);
    }
  }
}

}  // namespace
}  // namespace pvn3d::test
