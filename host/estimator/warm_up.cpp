// The warm-up frame (EstimatorOptions::warm_up). lavapipe creates a compute pipeline without
// generating its machine code: llvmpipe does that when the pipeline is first dispatched (first
// frame with a cold Mesa shader cache, tiny model: 7.8 s on Mesa 22.3 and 16 s on Mesa 25.0,
// later frames 52 ms and 89 ms; bench/RESULTS.md, "Time to first pose"). Dispatching each pipeline
// once on stand-in buffers would have to reproduce every binding's kind and texel format (they
// select llvmpipe's compiled variant) and keep every shader's reads in bounds; running the frame's
// own recorded command buffer once does both by construction. The frame is the model's size (within
// max_frame_pixels) with no valid depth, a frame the estimator takes from any app (the result says
// "not usable"), so nothing runs that a real frame could not run. Its results are never read, and
// nothing carries over: each frame sets the inputs it reads (set_frame_layout, the streamed
// frames, the label image with labels_from_frame); tests/runtime/estimator_warm_up_test.cpp and
// tests/runtime/frame_labels_test.cpp compare with unwarmed estimators.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "host/estimator/estimator_impl.h"
#include "host/estimator/frame_layouts.h"

namespace pvn3d {

void PoseEstimator::Impl::warm_up() {
  const auto start = Clock::now();
  // The model's size, or as much of it as EstimatorOptions::max_frame_pixels allows.
  int w = config.width, h = config.height;
  if (int64_t{w} * h > options.max_frame_pixels) {
    const int64_t most = options.max_frame_pixels;
    const double shrink = std::sqrt(static_cast<double>(most) / (static_cast<double>(w) * h));
    h = std::max(1, static_cast<int>(h * shrink));
    w = static_cast<int>(std::clamp<int64_t>(static_cast<int64_t>(w * shrink), 1, most / h));
  }
  const kernels::FrameLayout color = color_layout(w, h, ColorFormat::kRgb8, 0);
  const kernels::FrameLayout depth = depth_layout(w, h, DepthType::kU16, 0);
  // A plausible camera for the size (a 53 degree field of view, centred; millimetre depth), as
  // begin_frame() insists: only the depth, all zero, makes the frame empty.
  const float f = static_cast<float>(std::max(w, h));
  const CameraIntrinsics camera{f, f, 0.5f * static_cast<float>(w - 1),
                                0.5f * static_cast<float>(h - 1)};
  const int s = begin_frame(color, depth, camera, 1000.0f);
  const auto zeros = [&](const std::string& input, int64_t bytes) {
    const std::span<std::byte> to = plan->stream_staging(input, static_cast<size_t>(bytes));
    std::memset(to.data(), 0, to.size());
    return StreamSource{input, VK_NULL_HANDLE, 0, static_cast<VkDeviceSize>(bytes)};
  };
  std::vector<StreamSource> streams = {zeros(pre->color_frame_input(), color.bytes()),
                                       zeros(pre->depth_frame_input(), depth.bytes())};
  if (options.labels_from_frame) {
    // An all-background label image of the same size (EstimatorOptions::labels_from_frame).
    const std::vector<uint16_t> background(static_cast<size_t>(w) * static_cast<size_t>(h), 0);
    const kernels::FrameLayout labels =
        label_layout(LabelImage{w, h, background, 0}, static_cast<int>(config.num_classes));
    pre->set_label_layout(*plan, labels);
    streams.push_back(zeros(pre->label_frame_input(), labels.bytes()));
  }
  plan->select_slot(s);
  plan->submit(streams);
  // Compiling every shader is no frame: device_timeout_ms (which may be tight, even 0) bounds
  // frames; the warm-up gets at least the default 10 minutes, as the constants' upload does.
  plan->wait_for(std::max(options.device_timeout_ms * 1000000, kDefaultSubmitTimeoutNs));
  if (icp) icp->warm_up();
  startup.warm_up_frames = 1;
  startup.warm_up_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace pvn3d
