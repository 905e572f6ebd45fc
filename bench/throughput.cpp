#include "bench/throughput.h"

#include <chrono>
#include <cstdio>
#include <deque>
#include <thread>
#include <vector>

#include "bench/synthetic_frame.h"

namespace pvn3d::bench {

namespace {

using Clock = std::chrono::steady_clock;

// `frames` frames through `est` keeping up to `in_flight` submitted: waits for the oldest
// before submitting past the limit.
void pump(PoseEstimator& est, const Frame& frame, int frames, int in_flight) {
  std::deque<Ticket> pending;
  for (int i = 0; i < frames; ++i) {
    if (static_cast<int>(pending.size()) == in_flight) {
      est.wait(pending.front());
      pending.pop_front();
    }
    pending.push_back(est.submit(frame));
  }
  for (const Ticket t : pending)
    est.wait(t);
}

struct Mode {
  const char* name;
  int estimators, in_flight;
};

}  // namespace

nlohmann::json run_throughput(const std::string& model_path, const EstimatorOptions& options,
                              int frames, int warmup) {
  DeviceOptions d;
  d.device = options.device;
  const Device device = open_device(d);
  const Mode modes[] = {
      {"serial", 1, 1}, {"in flight 2", 1, 2}, {"2 threads", 2, 1}, {"2 x 2", 2, 2}};
  nlohmann::json out = nlohmann::json::array();
  std::printf("throughput on %s, %d timed frames per run\n", device.name().c_str(), frames);
  double serial_fps = 0;
  for (const Mode& m : modes) {
    EstimatorOptions o = options;
    o.frames_in_flight = m.in_flight;
    o.profile = false;
    std::vector<PoseEstimator> est;
    for (int e = 0; e < m.estimators; ++e)
      est.emplace_back(model_path, o, device);
    const SyntheticFrame sf = render_synthetic_frame(est[0].model().width, est[0].model().height);
    const Frame frame{sf.rgb_view(), sf.depth_view(), sf.k, sf.units_per_metre};
    for (PoseEstimator& e : est)
      pump(e, frame, warmup, m.in_flight);
    // The frames split between the estimators; each thread pumps its share.
    const auto start = Clock::now();
    std::vector<std::thread> threads;
    for (int e = 0; e < m.estimators; ++e) {
      const int share = frames / m.estimators + (e < frames % m.estimators ? 1 : 0);
      threads.emplace_back(
          [&, e, share] { pump(est[static_cast<size_t>(e)], frame, share, m.in_flight); });
    }
    for (std::thread& t : threads)
      t.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const double fps = frames / seconds;
    if (serial_fps == 0) serial_fps = fps;
    std::printf("  %-12s %d estimator(s) x %d in flight: %7.2f frames/s (%.2f x serial)\n", m.name,
                m.estimators, m.in_flight, fps, fps / serial_fps);
    out.push_back({{"mode", m.name},
                   {"estimators", m.estimators},
                   {"frames_in_flight", m.in_flight},
                   {"frames", frames},
                   {"seconds", seconds},
                   {"fps", fps}});
  }
  return {{"device", device.name()}, {"runs", out}};
}

}  // namespace pvn3d::bench
