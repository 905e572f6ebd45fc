#include "bench/first_pose.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>
#include <vector>

#include "bench/bench_util.h"
#include "bench/synthetic_frame.h"
#include "host/estimator/device_handle.h"
#include "runtime/context.h"

extern char** environ;

namespace pvn3d::bench {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// A fresh folder under the temporary directory, removed with everything in it at the end.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "pvn3d-first-pose-XXXXXX").string();
    if (!::mkdtemp(pattern.data()))
      throw std::runtime_error(pattern +
                               ": cannot make a temporary folder: " + std::strerror(errno));
    path = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

// Runs `args` (args[0] the program) with this process's environment but for `env` (set) and
// `unset`; returns its standard output. Throws when it cannot run or fails.
std::string run_child(const std::vector<std::string>& args,
                      const std::map<std::string, std::string>& env,
                      const std::vector<std::string>& unset) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    if (env.count(name) || std::find(unset.begin(), unset.end(), name) != unset.end()) continue;
    env_strings.push_back(entry);
  }
  for (const auto& [name, value] : env)
    env_strings.push_back(name + "=" + value);
  std::vector<char*> argv, envp;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (const std::string& e : env_strings)
    envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);

  int out[2];
  if (::pipe(out) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::close(out[0]);
    ::close(out[1]);
    ::execve(argv[0], argv.data(), envp.data());
    std::fprintf(stderr, "%s: cannot run: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(out[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buf, static_cast<size_t>(n));
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(args[0] + " " + args[1] + " failed (status " + std::to_string(status) +
                             "); its output: " + text);
  return text;
}

}  // namespace

int first_pose_child(const std::string& model_path, const EstimatorOptions& options,
                     int later_frames) {
  const auto start = Clock::now();
  const Device device = open_device(options.device);
  PoseEstimator est(model_path, options, device);
  const double construction_ms = ms_since(start);
  const SyntheticFrame sf = render_synthetic_frame(est.model().width, est.model().height);
  const Frame frame{sf.rgb_view(), sf.depth_view(), sf.k, sf.units_per_metre};
  const auto first = Clock::now();
  const FrameResult r = est.estimate(frame);
  const double first_ms = ms_since(first);
  std::vector<double> later;
  for (int i = 0; i < later_frames; ++i) {
    const auto t = Clock::now();
    est.estimate(frame);
    later.push_back(ms_since(t));
  }
  // A second estimator of the model on the same device, never warmed: the pipelines it creates
  // are the first one's (the device's pipeline cache), compiled by the first one's frames.
  EstimatorOptions second_options = options;
  second_options.warm_up = false;
  const auto second_start = Clock::now();
  PoseEstimator second(model_path, second_options, device);
  const double second_construction_ms = ms_since(second_start);
  const auto second_first = Clock::now();
  second.estimate(frame);
  const double second_first_ms = ms_since(second_first);
  const DeviceInfo& info = context_of(device)->info();
  std::cout << nlohmann::json{{"construction_ms", construction_ms},
                              {"warm_up_ms", est.startup().warm_up_ms},
                              {"first_frame_ms", first_ms},
                              {"later_frame_ms", median(later)},
                              {"second_construction_ms", second_construction_ms},
                              {"second_first_frame_ms", second_first_ms},
                              {"objects", r.objects.size()},
                              {"device", info.name},
                              {"driver", info.driver_info}}
                   .dump()
            << "\n";
  return 0;
}

nlohmann::json run_first_pose(const std::string& self, const std::string& model_path,
                              const EstimatorOptions& options, int later_frames) {
  const TempDir temp;
  nlohmann::json starts = nlohmann::json::array();
  std::string device, driver;
  for (const bool warm_up : {true, false}) {
    // One pair of cache folders per warm-up setting: its cold start fills them, its warm start
    // reads them.
    const std::filesystem::path caches = temp.path / (warm_up ? "warm-up" : "no-warm-up");
    std::filesystem::create_directories(caches / "mesa");
    std::filesystem::create_directories(caches / "pvn3d");
    const std::map<std::string, std::string> env = {
        {"MESA_SHADER_CACHE_DIR", (caches / "mesa").string()},
        {"PVN3D_PIPELINE_CACHE_DIR", (caches / "pvn3d").string()}};
    // A cache turned off from outside would make the warm start as cold as the first.
    const std::vector<std::string> unset = {"MESA_SHADER_CACHE_DISABLE", "MESA_GLSL_CACHE_DISABLE"};
    for (const char* caches_state : {"cold", "warm"}) {
      std::vector<std::string> args = {
          self,       "--first-pose-child",         "--model",  model_path,
          "--frames", std::to_string(later_frames), "--points", std::to_string(options.num_points)};
      if (!options.device.empty()) args.insert(args.end(), {"--device", options.device});
      if (!warm_up) args.push_back("--no-warm-up");
      if (options.precision != Precision::kAuto)
        args.insert(args.end(),
                    {"--precision", options.precision == Precision::kFp16 ? "fp16" : "fp32"});
      const std::string out = run_child(args, env, unset);
      const std::string line = out.substr(out.rfind('{'));
      nlohmann::json s = nlohmann::json::parse(line);
      device = s["device"];
      driver = s["driver"];
      s.erase("device");
      s.erase("driver");
      s["caches"] = caches_state;
      s["warm_up"] = warm_up;
      s["first_pose_ms"] = s["construction_ms"].get<double>() + s["first_frame_ms"].get<double>();
      starts.push_back(s);
    }
  }
  std::printf("time to first pose on %s (%s), %d later frames\n", device.c_str(), driver.c_str(),
              later_frames);
  std::printf(
      "  caches  warm-up  construction (warm-up)    first frame   first pose   later frames"
      "         2nd estimator: construction, first frame\n");
  for (const nlohmann::json& s : starts)
    std::printf(
        "  %-6s  %-7s  %9.1f ms (%8.1f ms)  %9.1f ms  %9.1f ms  %9.1f ms median  %9.1f ms  "
        "%9.1f ms\n",
        s["caches"].get<std::string>().c_str(), s["warm_up"].get<bool>() ? "on" : "off",
        s["construction_ms"].get<double>(), s["warm_up_ms"].get<double>(),
        s["first_frame_ms"].get<double>(), s["first_pose_ms"].get<double>(),
        s["later_frame_ms"].get<double>(), s["second_construction_ms"].get<double>(),
        s["second_first_frame_ms"].get<double>());
  return {{"device", device}, {"driver", driver}, {"starts", starts}};
}

}  // namespace pvn3d::bench
