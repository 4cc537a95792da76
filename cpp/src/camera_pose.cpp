// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/camera_pose.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace layerscan {

Eigen::Matrix4d camera_pose(double height, double pitch, double roll, double x, double y) {
  Eigen::Matrix3d level;  // optical axes in the base frame: z -> +x, x -> -y, y -> -z
  level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = tilt * level;
  T.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, height);
  return T;
}

Tilt tilt_of(const Eigen::Vector3d& up) {
  // camera_pose(h, pitch, roll) sees up as (-sin r cos p, -cos r cos p, -sin p).
  return {std::asin(std::clamp(-up.z(), -1.0, 1.0)), std::atan2(-up.x(), -up.y())};
}

Tilt tilt_of(const Eigen::Matrix4d& T) {
  return tilt_of(Eigen::Vector3d(T.block<1, 3>(2, 0).transpose()));
}

}  // namespace layerscan
