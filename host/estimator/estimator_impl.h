// PoseEstimator's state (include/pvn3d/pose_estimator.h): preprocessing, network and voting on
// one graph, compiled once into a plan with one slot per frame in flight. Per frame: the frame's
// bytes into the slot's staging (or a copy from the app's VkBuffer), one submission, then on
// wait() the read-back and the fit. Internal; host/estimator/pose_estimator.cpp and
// vulkan_frames.cpp implement it.
#pragma once

#include <chrono>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/estimator/pose_confidence.h"
#include "host/model_file.h"
#include "host/network_config.h"
#include "host/pose/icp_refiner.h"
#include "host/pose/post_processor.h"
#include "host/preprocess/preprocessor.h"
#include "kernels/frame_resample.h"
#include "pvn3d/pose_estimator.h"
#include "runtime/context.h"
#include "runtime/plan.h"

namespace pvn3d {

struct PoseEstimator::Impl {
  using Clock = std::chrono::steady_clock;

  // One frame in flight.
  struct Slot {
    uint64_t ticket = 0;  // 0: free
    Clock::time_point start, submitted;
    double upload_ms = 0;
    kernels::Intrinsics model_camera;  // the frame's intrinsics at the model's size
  };

  Impl(const std::string& path, const EstimatorOptions& o, std::shared_ptr<Context> c);

  // The frame's layouts and intrinsics into a free slot (the caller then fills the frame's
  // bytes and submits it); returns the slot. Throws std::invalid_argument for a bad frame or
  // when every slot is in flight.
  int begin_frame(const kernels::FrameLayout& color, const kernels::FrameLayout& depth,
                  const CameraIntrinsics& camera, float depth_scale);
  Ticket submit_host(const Frame& frame);
  // Submits slot `slot` with `streams` and `sync`; a device failure fails the estimator.
  Ticket submit_slot(int slot, std::span<const StreamSource> streams, const SubmitSync& sync);
  bool poll(Ticket ticket);
  FrameResult wait(Ticket ticket);

  // Runs a frame of the model's size with no valid depth through slot 0 and ICP's plan once,
  // results unread (EstimatorOptions::warm_up; host/estimator/warm_up.cpp).
  void warm_up();
  // Throws StateError when a device error failed the estimator earlier.
  void check_usable() const;
  // Runs `f`; a VulkanError (the device failed: lost, out of memory, timed out) fails the
  // estimator and is rethrown.
  template <typename F>
  auto guarded(F&& f) -> decltype(f());

  int slot_of(Ticket ticket, const char* what) const;
  // The poses as the API reports them, each with its confidence (host/estimator/
  // pose_confidence.h) from the instance's points and the depth the device saw.
  std::vector<ObjectPose> to_object_poses(const std::vector<pose::InstancePose>& poses,
                                          const pose::InstancePoints& points,
                                          const DepthFrame& depth, int valid_points) const;

  std::shared_ptr<Context> ctx;
  Model model;
  NetworkConfig config;
  EstimatorOptions options;
  ModelSummary summary;
  std::unique_ptr<preprocess::Preprocessor> pre;
  std::unique_ptr<pose::PostProcessor> post;
  std::unique_ptr<Plan> plan;
  std::unique_ptr<pose::IcpRefiner> icp;
  std::vector<Slot> slots;
  uint64_t next_ticket = 1;
  std::string failure;  // the first device error, once there was one
  std::vector<NodeTime> last_nodes;
  std::vector<float> depth_metres;  // the waited-for frame's depth at the model's size
  StartupSummary startup;
  Precision precision = Precision::kFp32;  // resolved
};

template <typename F>
auto PoseEstimator::Impl::guarded(F&& f) -> decltype(f()) {
  check_usable();
  try {
    return f();
  } catch (const VulkanError& e) {
    failure = e.what();
    throw;
  }
}

}  // namespace pvn3d
