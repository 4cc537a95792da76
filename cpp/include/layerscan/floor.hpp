// SPDX-License-Identifier: BSD-3-Clause
// Floor calibration: the camera's pose T_base_camera from the floor it sees (the robot frame of
// paper section III: z up, the ground at z = 0).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "layerscan/depth_image.hpp"
#include "layerscan/structured_light.hpp"

namespace layerscan {

/// Options of estimate_floor(): the prior on the camera's tilt and the support a floor needs.
struct FloorOptions {
  /// Direction expected to be up, in the optical frame (x right, y down, z forward); the
  /// default is a level camera. An IMU's gravity (negated) makes a better prior.
  Eigen::Vector3d up_prior{0.0, -1.0, 0.0};
  double max_tilt = 0.9;  ///< rad: largest angle between the floor normal and up_prior
  /// rad: spread of the tilt prior; candidate planes' support is weighted by
  /// exp(-tilt^2 / (2 tilt_sigma^2)) when the best-supported plane is chosen.
  double tilt_sigma = 0.35;
  double distance_threshold = 0.03;  ///< m: RANSAC inlier distance to a candidate plane
  double min_inlier_ratio = 0.02;    ///< share of the valid points the floor must hold
  int min_inliers = 200;             ///< fewest sampled points the floor must hold
  /// Share of the points that may lie more than below_margin (plus 2 sigma) under the floor: a
  /// plane with more beneath it is a table top, not the floor.
  double max_below_ratio = 0.03;
  double below_margin = 0.05;  ///< m
  int stride = 2;              ///< pixels: depth images are sampled every stride rows and columns
  int max_points = 6000;       ///< points the RANSAC stage looks at (a regular subset)
  int max_iterations = 150;    ///< RANSAC iterations per candidate plane
  double sample_radius = 0.3;  ///< m: the three points of a RANSAC hypothesis lie this close
  int max_planes = 4;          ///< candidate planes searched before choosing the floor
  double depth_max = 10.0;     ///< m: depth beyond this is no measurement
  /// m: local normals of image (or organized-cloud) points come from neighbours this far away
  double normal_baseline = 0.08;
  /// rad: a point whose local normal is farther than this from the plane's is not on it (the
  /// foot of a wall lies near the floor but faces sideways)
  double normal_tolerance = 0.5;
  /// Depth noise sigma(z) = sigma_0 + sigma_2 (z - 0.4)^2 (structured_light_sigma): it weights
  /// the least-squares refinement and bounds its inlier distance.
  double sigma_0 = StructuredLightNoise::sigma_0;  ///< m
  double sigma_2 = StructuredLightNoise::sigma_2;  ///< 1/m
};

/// The floor seen by the camera and the pose it implies.
struct FloorEstimate {
  /// Optical frame -> robot frame: z up, the floor at z = 0, the origin directly below the
  /// optical centre, x the optical axis projected on the floor. Equals
  /// camera_pose(height, pitch, roll).
  Eigen::Matrix4d T_base_camera = Eigen::Matrix4d::Identity();
  double height = 0;  ///< m, of the optical centre above the floor
  double pitch = 0;   ///< rad, positive looks down (camera_pose's convention)
  double roll = 0;    ///< rad (camera_pose's convention)
  /// The floor in the optical frame: n . X + d = 0 with n = plane.head<3>() the unit normal
  /// pointing up (toward the camera) and d = plane(3) = height.
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();
  double inlier_ratio = 0;  ///< share of the valid points on the floor
  int inliers = 0;          ///< sampled points on the floor
  int points = 0;           ///< valid sampled points looked at
  double rms = 0;           ///< m, RMS distance of the inliers to the floor
};

/// The floor among unordered points in the optical frame (m; non-finite points are skipped): PCL's
/// sample consensus with a plane model constrained about up_prior finds candidate planes, the
/// lowest well-supported one with nothing substantial below it is the floor, and a least-squares
/// fit weighted by the depth noise refines it. Throws std::invalid_argument when there is no floor
/// in view (too few points, no plane within max_tilt of the prior, too little support).
FloorEstimate estimate_floor(const std::vector<Eigen::Vector3f>& points,
                             const FloorOptions& options = {});

/// The floor of one depth image (see DepthImage for units and "no measurement").
FloorEstimate estimate_floor(const DepthImage& depth, const Intrinsics& intrinsics,
                             const FloorOptions& options = {});

/// The floor of several frames of a camera that did not move (their points pooled).
FloorEstimate estimate_floor(const std::vector<DepthImage>& frames, const Intrinsics& intrinsics,
                             const FloorOptions& options = {});

/// The floor of an organized cloud in the optical frame: height rows of width points, row-major
/// (NaN = no point). Its grid gives each point a local normal, as with depth images.
FloorEstimate estimate_floor(const std::vector<Eigen::Vector3f>& grid, int width, int height,
                             const FloorOptions& options = {});

/// Throws std::invalid_argument naming the field when the options are unusable.
void validate(const FloorOptions& options);

}  // namespace layerscan
