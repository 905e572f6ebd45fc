// The `estimate --overlay` picture: each object's 3D bounding box and axes projected onto the
// RGB image, with its class name. Drawn with OpenCV (the CLI's optional dependency; the library
// does not need it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pvn3d/pose_estimator.h"

namespace pvn3d::cli {

// The image file's bytes, of the type `path`'s extension names (written by the caller, after
// every output is ready, with host/io/files.h write_file_atomically).
std::vector<uint8_t> encode_overlay(const std::string& path, const ColorImage& rgb,
                                    const CameraIntrinsics& k,
                                    const std::vector<ObjectPose>& objects,
                                    const std::vector<ObjectSummary>& info);
// Before the work: throws UsageError when `path` has no extension OpenCV can write.
void check_overlay_path(const std::string& path);

}  // namespace pvn3d::cli
