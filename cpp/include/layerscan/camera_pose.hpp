// SPDX-License-Identifier: BSD-3-Clause
// The extrinsic of a camera mounted on a robot, from the numbers one measures on it.
#pragma once

#include <Eigen/Core>

namespace layerscan {

/// T_base_camera of a camera at (x, y, height) in the base frame (m) that looks along +x,
/// pitched down by pitch and rolled by roll (rad): optical z forward, x right, y down.
Eigen::Matrix4d camera_pose(double height, double pitch = 0, double roll = 0, double x = 0,
                            double y = 0);

/// Pitch and roll (rad) in camera_pose's convention of a camera that sees the robot's up
/// direction as up_optical (a unit vector in its optical frame).
struct Tilt {
  double pitch = 0, roll = 0;
};
Tilt tilt_of(const Eigen::Vector3d& up_optical);

/// The tilt of T_base_camera: its robot up direction seen in the optical frame.
Tilt tilt_of(const Eigen::Matrix4d& T_base_camera);

}  // namespace layerscan
