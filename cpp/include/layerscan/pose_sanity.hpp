// SPDX-License-Identifier: BSD-3-Clause
// Pose sanity: a wrong T_base_camera gives empty or meaningless slices (paper section III cuts
// the cloud at heights above the ground), so the usual mistakes are named instead of hidden.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "layerscan/depth_image.hpp"
#include "layerscan/pcl_fwd.hpp"
#include "layerscan/range_cut.hpp"

namespace layerscan {

/// Limits beyond which a pose is most likely a unit mistake.
struct PoseLimits {
  double max_height = 3.0;    ///< m: a camera higher than this was probably given in millimetres
  double max_angle = 1.2;     ///< rad: |pitch| or |roll| beyond this was probably given in degrees
  double below_share = 0.2;   ///< share of the frame's points more than below_margin under the
  double below_margin = 0.1;  ///< ground (m) that makes a pose suspect
};

/// The mistakes the numbers of a pose show (height in m, pitch and roll in rad, as given to
/// camera_pose), one message each with its likely cause; empty when they look like a camera on
/// a robot.
std::vector<std::string> pose_warnings(double height, double pitch, double roll,
                                       const PoseLimits& limits = {});

/// The same for a transform (its angles are known only modulo 2 pi, so 20 "degrees" given as
/// radians may look like 1.15 rad: the frame checks of the Extractor catch those).
std::vector<std::string> pose_warnings(const Eigen::Matrix4d& T_base_camera,
                                       const PoseLimits& limits = {});

/// What a sparse sample of a frame says about its pose.
struct FrameCheck {
  int valid = 0;  ///< sampled pixels with a measurement
  int below = 0;  ///< of those, more than below_margin under the ground
};

/// Samples every step-th pixel of every step-th row of depth, moved by T_base_camera; cut, when
/// given (reset for the config), also receives the sampled pixels the config measures.
FrameCheck check_frame(const DepthImage& depth, const Intrinsics& intrinsics,
                       const Eigen::Matrix4d& T_base_camera, int step,
                       const PoseLimits& limits = {}, RangeCut* cut = nullptr);

/// The same for a cloud already in the robot frame: every step-th point.
FrameCheck check_frame(const pcl::PointCloud<pcl::PointXYZ>& cloud, int step,
                       const PoseLimits& limits = {}, RangeCut* cut = nullptr);
/// The same for n points at xyz[i * stride + 0, 1, 2].
FrameCheck check_frame(const float* xyz, std::size_t n, std::size_t stride, int step,
                       const PoseLimits& limits = {}, RangeCut* cut = nullptr);

}  // namespace layerscan
