// What a pvn3d::Device (include/pvn3d/pose_estimator.h) holds: the shared Context. Internal: an
// app sees only the opaque handle.
#pragma once

#include <memory>

#include "pvn3d/pose_estimator.h"
#include "runtime/context.h"

namespace pvn3d {

struct Device::Impl {
  std::shared_ptr<Context> context;
};

// An empty Device for nullptr.
Device device_from_context(std::shared_ptr<Context> context);
// nullptr for an empty Device.
std::shared_ptr<Context> context_of(const Device& device);

}  // namespace pvn3d
