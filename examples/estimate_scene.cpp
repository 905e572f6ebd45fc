// A frame from files through an installed pvn3d (examples/CMakeLists.txt): reads an RGB PNG, a
// 16-bit depth PNG and a BOP camera.json, estimates the poses with pvn3d::PoseEstimator and prints
// them. Given the scene's BOP scene_gt.json as well, it compares every ground-truth object's
// translation with the pose estimated for its class and fails when one is missing or further off
// than --max-error-cm (5 cm by default).
//
//   estimate_scene MODEL RGB.png DEPTH.png CAMERA.json [SCENE_GT.json [MAX_ERROR_CM]]
#include <pvn3d/pose_estimator.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>

namespace {

template <typename T>
struct Image {
  int width = 0, height = 0;
  std::unique_ptr<T, void (*)(void*)> pixels{nullptr, stbi_image_free};
};

Image<uint8_t> read_rgb(const std::string& path) {
  Image<uint8_t> im;
  int channels = 0;
  im.pixels.reset(stbi_load(path.c_str(), &im.width, &im.height, &channels, 3));
  if (!im.pixels) throw std::runtime_error(path + ": " + stbi_failure_reason());
  return im;
}

Image<uint16_t> read_depth(const std::string& path) {
  Image<uint16_t> im;
  int channels = 0;
  im.pixels.reset(stbi_load_16(path.c_str(), &im.width, &im.height, &channels, 1));
  if (!im.pixels) throw std::runtime_error(path + ": " + stbi_failure_reason());
  return im;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be opened");
  return nlohmann::json::parse(in);
}

int run(int argc, char** argv) {
  if (argc < 5 || argc > 7) {
    std::fprintf(stderr,
                 "usage: %s MODEL RGB.png DEPTH.png CAMERA.json [SCENE_GT.json [MAX_ERROR_CM]]\n",
                 argv[0]);
    return 2;
  }
  const Image<uint8_t> rgb = read_rgb(argv[2]);
  const Image<uint16_t> depth = read_depth(argv[3]);
  const nlohmann::json cam = read_json(argv[4]);

  pvn3d::Frame frame;
  const size_t pixels = static_cast<size_t>(rgb.width) * rgb.height;
  frame.color = {rgb.width, rgb.height, {rgb.pixels.get(), pixels * 3}};
  frame.depth = {depth.width,
                 depth.height,
                 {depth.pixels.get(), static_cast<size_t>(depth.width) * depth.height}};
  frame.camera = {cam.at("fx").get<float>(), cam.at("fy").get<float>(), cam.at("cx").get<float>(),
                  cam.at("cy").get<float>()};
  // BOP's depth_scale is millimetres per depth unit; pvn3d's, depth units per metre.
  frame.depth_scale = 1000.0f / cam.at("depth_scale").get<float>();

  pvn3d::PoseEstimator estimator(argv[1]);
  std::printf("pvn3d %s on %s, model %s %d x %d\n", pvn3d::version(),
              estimator.device_name().c_str(), estimator.model().config.c_str(),
              estimator.model().width, estimator.model().height);
  const pvn3d::Ticket ticket = estimator.submit(frame);  // returns once the frame is uploaded
  const pvn3d::FrameResult result = estimator.wait(ticket);
  if (!result.usable) {
    std::printf("frame not usable: %s\n", result.reason.c_str());
    return 1;
  }
  for (const pvn3d::ObjectPose& o : result.objects)
    std::printf("%-10s t = (%7.4f %7.4f %7.4f) m  score %.2f\n", o.class_name.c_str(),
                o.translation[0], o.translation[1], o.translation[2], o.score);
  std::printf("%zu objects in %.1f ms\n", result.objects.size(), result.times.total_ms);
  if (argc < 6) return 0;

  const double max_error_m = (argc == 7 ? std::stod(argv[6]) : 5.0) / 100.0;
  int failures = 0;
  for (const nlohmann::json& gt : read_json(argv[5]).begin()->get<nlohmann::json>()) {
    const int id = gt.at("obj_id").get<int>();
    const auto t = gt.at("cam_t_m2c").get<std::vector<double>>();  // millimetres
    double best = INFINITY;
    for (const pvn3d::ObjectPose& o : result.objects)
      if (o.class_id == id)
        best = std::min(best,
                        std::hypot(o.translation[0] - t[0] / 1000, o.translation[1] - t[1] / 1000,
                                   o.translation[2] - t[2] / 1000));
    const bool ok = best <= max_error_m;
    failures += !ok;
    std::printf("ground truth object %d: translation error %.1f cm %s\n", id, best * 100,
                ok ? "ok" : "FAILED");
  }
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const pvn3d::Error& e) {  // the model, the device, a file
    std::fprintf(stderr, "pvn3d: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  return 1;
}
