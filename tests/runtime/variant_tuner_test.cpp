// The variant tuner (runtime/variant_tuner.h): the fastest candidate is chosen by the times it is
// given, remembered in memory and on disk for the same device only, a damaged or foreign file or
// a stale variant is measured again with the reason; and a Context that autotunes chooses its
// GEMM blocks by timing them, with results that still match the CPU reference.
#include "runtime/variant_tuner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/conv2d_tuning.h"
#include "kernels/gemm.h"
#include "kernels/gemm_tuning.h"
#include "runtime/context.h"
#include "runtime/pipeline_cache_file.h"
#include "tests/support/compare.h"
#include "tests/support/device_test.h"
#include "tests/support/random.h"
#include "tests/support/temp_dir.h"

namespace pvn3d::test {
namespace {

DeviceInfo device_a() {
  DeviceInfo info;
  info.vendor_id = 0x10de;
  info.device_id = 0x2330;
  info.driver_version = 0x9b1c4000;
  for (size_t i = 0; i < info.pipeline_cache_uuid.size(); ++i)
    info.pipeline_cache_uuid[i] = static_cast<uint8_t>(i);
  return info;
}

DeviceInfo device_b() {
  DeviceInfo info = device_a();
  info.driver_version = 0x9b1c4001;  // the same GPU after a driver update
  return info;
}

const std::vector<std::string> kCandidates = {"a", "b", "c"};

// A timer with fixed times per candidate that counts its calls.
struct FakeTimer {
  std::map<std::string, double> ms;
  int calls = 0;
  double operator()(const std::string& v) {
    ++calls;
    const auto it = ms.find(v);
    if (it == ms.end()) throw std::runtime_error("cannot run " + v);
    return it->second;
  }
};

std::string choose(VariantTuner& t, FakeTimer& timer, const std::string& shape = "M=1 K=2 N=3") {
  return t.choose("gemm", shape, kCandidates, [&](const std::string& v) { return timer(v); });
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::trunc) << text;
}

TEST(VariantTuner, TheFastestCandidateIsChosenOnceAndRemembered) {
  VariantTuner t(device_a(), {});
  FakeTimer timer{{{"a", 3.0}, {"b", 1.5}, {"c", 2.0}}};
  EXPECT_EQ(choose(t, timer), "b");
  EXPECT_EQ(timer.calls, 3);
  EXPECT_EQ(choose(t, timer), "b");
  EXPECT_EQ(timer.calls, 3);  // remembered: not timed again
  EXPECT_EQ(choose(t, timer, "M=1 K=2 N=4"), "b");
  EXPECT_EQ(timer.calls, 6);  // another shape is timed
  ASSERT_EQ(t.choices().size(), 2u);
  EXPECT_EQ(t.choices()[0].ms.at("a"), 3.0);
  EXPECT_EQ(t.last_error(), "");
}

TEST(VariantTuner, ACandidateThatFailsIsSkippedAndAllFailingIsAnError) {
  VariantTuner t(device_a(), {});
  FakeTimer some{{{"c", 9.0}}};
  EXPECT_EQ(choose(t, some), "c");
  FakeTimer none;
  try {
    choose(t, none, "M=9 K=9 N=9");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("every candidate for gemm M=9 K=9 N=9 failed (a: cannot "
                                         "run a; b: cannot run b; c: cannot run c)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(t.choose("gemm", "M=1", {}, [](const std::string&) { return 1.0; }),
               std::invalid_argument);
}

TEST(VariantTuner, ChoicesPersistForTheSameDeviceAndDriverOnly) {
  TempDir dir;
  const auto path_a = dir.path() / variant_tuner_file_name(device_a());
  EXPECT_EQ(variant_tuner_file_name(device_a()),
            "variants-10de-2330-9b1c4000-000102030405060708090a0b0c0d0e0f.json");
  {
    VariantTuner t(device_a(), path_a);
    FakeTimer timer{{{"a", 3.0}, {"b", 1.0}, {"c", 2.0}}};
    EXPECT_EQ(choose(t, timer), "b");
    EXPECT_EQ(t.last_error(), "");
  }
  ASSERT_TRUE(std::filesystem::exists(path_a));
  {
    VariantTuner t(device_a(), path_a);
    EXPECT_EQ(t.loaded(), 1u);
    FakeTimer timer{{{"a", 0.1}, {"b", 9.0}, {"c", 9.0}}};
    EXPECT_EQ(choose(t, timer), "b");  // the file's choice, not a new measurement
    EXPECT_EQ(timer.calls, 0);
  }
  // The same file presented to another driver build is refused and measured again.
  const auto path_b = dir.path() / variant_tuner_file_name(device_b());
  std::filesystem::copy_file(path_a, path_b);
  {
    VariantTuner t(device_b(), path_b);
    EXPECT_EQ(t.loaded(), 0u);
    EXPECT_NE(t.last_error().find("written for another device or driver build"), std::string::npos)
        << t.last_error();
    FakeTimer timer{{{"a", 0.1}, {"b", 9.0}, {"c", 9.0}}};
    EXPECT_EQ(choose(t, timer), "a");
    EXPECT_EQ(timer.calls, 3);
  }
}

TEST(VariantTuner, DamagedFilesAndStaleVariantsAreMeasuredAgainWithTheReason) {
  TempDir dir;
  const auto path = dir.path() / "variants.json";
  FakeTimer timer{{{"a", 2.0}, {"b", 1.0}, {"c", 3.0}}};
  const std::pair<std::string, std::string> damaged[] = {
      {"{\"format\": \"pvn3d-vk variant choices\", \"version\": 1, \"dev", "not JSON"},
      {"[1, 2]", "not JSON"},
      {"{\"format\": \"something else\", \"version\": 1}", "not a variant choice file"},
      {"{\"format\": \"pvn3d-vk variant choices\", \"version\": 1, \"device\": \"" +
           device_cache_key(device_a()) + "\"}",
       "no \"choices\" array"},
  };
  for (const auto& [text, why] : damaged) {
    write_text(path, text);
    VariantTuner t(device_a(), path);
    EXPECT_EQ(t.loaded(), 0u) << text;
    EXPECT_NE(t.last_error().find(why), std::string::npos) << text << ": " << t.last_error();
    const int before = timer.calls;
    EXPECT_EQ(choose(t, timer), "b");
    EXPECT_EQ(timer.calls, before + 3);
  }
  // After the last measurement the file is whole again and holds the choice.
  EXPECT_EQ(VariantTuner(device_a(), path).loaded(), 1u);
  // A remembered variant that is no longer a candidate.
  write_text(path, "{\"format\": \"pvn3d-vk variant choices\", \"version\": 1, \"device\": \"" +
                       device_cache_key(device_a()) +
                       "\", \"choices\": [{\"op\": \"gemm\", \"shape\": \"M=1 K=2 N=3\", "
                       "\"variant\": \"gone\"}, {\"op\": 5}]}");
  VariantTuner t(device_a(), path);
  EXPECT_EQ(t.loaded(), 1u);
  EXPECT_NE(t.last_error().find("a choice without string op, shape and variant was skipped"),
            std::string::npos)
      << t.last_error();
  EXPECT_EQ(choose(t, timer), "b");
  EXPECT_NE(t.last_error().find("names variant 'gone', which is not a candidate any more"),
            std::string::npos)
      << t.last_error();
}

TEST(VariantTuner, AnUnwritableFolderCostsTheFileNotTheChoice) {
  TempDir dir;
  write_text(dir.path() / "file", "x");
  VariantTuner t(device_a(), dir.path() / "file" / "variants.json");
  FakeTimer timer{{{"a", 2.0}, {"b", 1.0}, {"c", 3.0}}};
  EXPECT_EQ(choose(t, timer), "b");
  EXPECT_NE(t.last_error().find("cannot create the folder"), std::string::npos) << t.last_error();
}

TEST(GemmTuning, TimedColumnsKeepTheRemainderModFour) {
  EXPECT_EQ(kernels::tuning_columns(1), 1);
  EXPECT_EQ(kernels::tuning_columns(4096), 4096);
  EXPECT_EQ(kernels::tuning_columns(12288), 4096);
  EXPECT_EQ(kernels::tuning_columns(12290), 4098);
  EXPECT_THROW(kernels::time_gemm_variant(context(), 8, 8, 8, kernels::GemmVariant::kAuto),
               std::invalid_argument);
}

// A Context that autotunes times every texel block of each GEMM shape once, keeps the choice on
// disk, and its GEMMs still match the reference whatever was chosen.
TEST_F(DeviceTest, AnAutotuningContextChoosesGemmBlocksByTiming) {
  TempDir dir;
  ContextOptions options = ContextOptions::from_environment();
  options.validation = true;
  options.pipeline_cache_dir = dir.path();
  options.autotune = true;
  options.variant_overrides.erase("gemm");
  const int64_t m = 37, k = 45, n = 301;
  const auto x = random_uniform(k * n, "tunex");
  const auto w = random_uniform(m * k, "tunew");
  const auto b = random_uniform(m, "tuneb");
  auto run = [&](Context& c) {
    Graph g;
    g.output("y",
             kernels::add_gemm(g, "gemm", g.input("x", f32({k, n})), w, b, m, k, {.relu = true}));
    const auto got = run_graph(c, g, {{"x", x}}, "y");
    PVN3D_EXPECT_CONFORMS("tuned_gemm_M37_K45_N301", got,
                          kernels::gemm_reference(x, k, n, w, b, m, true));
  };
  {
    Context tuned(options);
    ASSERT_NE(tuned.tuner(), nullptr);
    run(tuned);
    const std::vector<TunedChoice> choices = tuned.tuner()->choices();
    ASSERT_EQ(choices.size(), 1u);
    EXPECT_EQ(choices[0].op, "gemm");
    EXPECT_EQ(choices[0].shape, "M=37 K=45 N=301");
    EXPECT_EQ(choices[0].ms.size(), tuned.info().is_cpu() ? 4u : 5u);
    for (const auto& [variant, ms] : choices[0].ms)
      EXPECT_GT(ms, 0.0) << variant;
    EXPECT_EQ(tuned.tuner()->last_error(), "");
    for (const std::string& msg : tuned.validation_messages())
      ADD_FAILURE() << msg;
  }
  {
    Context again(options);
    EXPECT_EQ(again.tuner()->loaded(), 1u);
    run(again);
    EXPECT_TRUE(again.tuner()->choices()[0].ms.empty());  // read, not measured
  }
  options.autotune = false;
  EXPECT_EQ(Context(options).tuner(), nullptr);
}

// The direct convolution's two shaders are timed the same way, on a band of at most 4096 output
// pixels, and the plan computes the reference whichever wins.
TEST_F(DeviceTest, AnAutotuningContextChoosesTheDirectConvolutionsShaderByTiming) {
  using kernels::Conv2dParams;
  EXPECT_EQ(kernels::conv2d_tuning_rows(Conv2dParams::square(3, 8, 7, 2, 3), 480, 640), 26);
  EXPECT_EQ(kernels::conv2d_tuning_rows(Conv2dParams::square(3, 8, 3, 1, 1), 5, 9), 5);
  EXPECT_EQ(kernels::conv2d_tuning_rows(Conv2dParams::square(3, 8, 1, 1, 0), 100, 8192), 1);
  EXPECT_THROW(kernels::time_conv2d_variant(context(), Conv2dParams::square(1, 1, 1), 1, 1,
                                            kernels::Conv2dVariant::kAuto),
               std::invalid_argument);
  TempDir dir;
  ContextOptions options = ContextOptions::from_environment();
  options.validation = true;
  options.pipeline_cache_dir = dir.path();
  options.autotune = true;
  options.variant_overrides.erase("conv2d");
  Conv2dParams p = Conv2dParams::square(5, 11, 3, 2, 1);
  p.activation = kernels::Activation::kRelu;
  const int64_t h = 97, w = 61;
  const auto x = random_uniform(p.in_channels * h * w, "tuneconvx");
  const auto weight = random_uniform(p.out_channels * p.gemm_k(), "tuneconvw", -0.3f, 0.3f);
  const auto bias = random_uniform(p.out_channels, "tuneconvb");
  Context tuned(options);
  Graph g;
  g.output("y", kernels::add_conv2d(g, "conv", g.input("x", f32({p.in_channels, h, w})), p,
                                    {weight, bias, {}}, {}, {},
                                    {.algorithm = kernels::ConvAlgorithm::kDirect}));
  const auto got = run_graph(tuned, g, {{"x", x}}, "y");
  PVN3D_EXPECT_CONFORMS("tuned_conv2d_5to11_k3s2_97x61", got,
                        kernels::conv2d_reference(x, h, w, p, weight, bias));
  const std::vector<TunedChoice> choices = tuned.tuner()->choices();
  ASSERT_EQ(choices.size(), 1u);
  EXPECT_EQ(choices[0].op, "conv2d");
  EXPECT_EQ(choices[0].shape, p.str() + " in 97x61");
  ASSERT_EQ(choices[0].ms.size(), 2u);
  for (const auto& [variant, ms] : choices[0].ms)
    EXPECT_GT(ms, 0.0) << variant;
  for (const std::string& msg : tuned.validation_messages())
    ADD_FAILURE() << msg;
}

}  // namespace
}  // namespace pvn3d::test
