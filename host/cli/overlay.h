// The `estimate --overlay` picture: each object's 3D bounding box and axes projected onto the
// RGB image, with its class name. Drawn with OpenCV (the CLI's optional dependency; the library
// does not need it).
#pragma once

#include <string>
#include <vector>

#include "pvn3d/pose_estimator.h"

namespace pvn3d::cli {

void write_overlay(const std::string& path, const RgbImage& rgb, const CameraIntrinsics& k,
                   const std::vector<ObjectPose>& objects, const std::vector<ObjectSummary>& info);

}  // namespace pvn3d::cli
