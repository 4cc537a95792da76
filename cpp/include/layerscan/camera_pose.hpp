// SPDX-License-Identifier: BSD-3-Clause
// The extrinsic of a camera mounted on a robot, from the numbers one measures on it.
#pragma once

#include <Eigen/Core>

namespace layerscan {

/// T_base_camera of a camera at (x, y, height) in the base frame (m) that looks along +x,
/// pitched down by pitch and rolled by roll (rad): optical z forward, x right, y down.
Eigen::Matrix4d camera_pose(double height, double pitch = 0, double roll = 0, double x = 0,
                            double y = 0);

}  // namespace layerscan
