// SPDX-License-Identifier: BSD-3-Clause
// A non-owning view of a depth image and the pinhole model that back-projects it.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

namespace layerscan {

/// Pinhole intrinsics of the depth camera (pixels); optical frame x right, y down, z forward.
struct Intrinsics {
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
};

enum class DepthEncoding { UInt16, Float32 };

/// Depth along the optical axis, row-major; value * scale is metres. 0, NaN, inf and values
/// outside (depth_min, depth_max] are "no measurement".
struct DepthImage {
  const void* data = nullptr;
  int width = 0, height = 0;
  std::ptrdiff_t row_stride = 0;  ///< bytes from one row to the next
  DepthEncoding encoding = DepthEncoding::UInt16;
  double scale = 0.001;  ///< metres per unit (0.001 for OpenNI2 millimetres)

  static DepthImage uint16(const std::uint16_t* data, int width, int height, double scale = 0.001);
  static DepthImage float32(const float* data, int width, int height, double scale = 1.0);
};

/// Throws std::invalid_argument naming the field when the intrinsics are not a usable camera.
void validate(const Intrinsics& intrinsics);
/// Throws std::invalid_argument when the view is empty, null or its stride too small.
void validate(const DepthImage& depth);
/// Throws std::invalid_argument when the values of depth cannot be in its unit (a sparse sample):
/// float32 metres whose median exceeds 50 (millimetres?), uint16 millimetres none of which
/// exceeds 20 (metres?). Only for the default scales (1 and 0.001): a scale given means the
/// caller chose the unit.
void check_units(const DepthImage& depth);

/// Throws std::invalid_argument unless T is a finite rigid transform (orthonormal rotation with
/// determinant +1, last row 0 0 0 1); name is the argument's name for the message.
void validate_rigid(const Eigen::Matrix4d& T, const char* name = "T_base_camera");

}  // namespace layerscan
