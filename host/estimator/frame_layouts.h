// An application's frame (include/pvn3d/pose_estimator.h: ColorImage, DepthImage, or the
// VkBuffers of vulkan_interop.h) as the resampling shaders read it (kernels/frame_resample.h),
// checked: every problem is a std::invalid_argument naming the image and what is wrong.
#pragma once

#include <cstddef>

#include "kernels/frame_resample.h"
#include "pvn3d/pose_estimator.h"

namespace pvn3d {

// `row_stride` 0 means packed rows. Sizes 1 to kernels::kMaxFrameSide.
kernels::FrameLayout color_layout(int width, int height, ColorFormat format, size_t row_stride);
kernels::FrameLayout depth_layout(int width, int height, DepthType type, size_t row_stride);

// The same, and the image's memory must hold the layout's bytes.
kernels::FrameLayout color_layout(const ColorImage& image);
kernels::FrameLayout depth_layout(const DepthImage& image);
// A LabelImage as a u16 layout; every value must be below `classes` (the error names the first
// pixel that is not).
kernels::FrameLayout label_layout(const LabelImage& image, int classes);

}  // namespace pvn3d
