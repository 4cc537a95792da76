// SPDX-License-Identifier: BSD-3-Clause
// A Kinect-like depth camera and its noise models, for the simulator.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "layerscan/depth_image.hpp"
#include "layerscan/sim/scene.hpp"

namespace layerscan::sim {

struct Camera {
  int width = 640, height = 480;  ///< pixels
  Intrinsics intrinsics;          ///< default f = 525, centre (319.5, 239.5)
  Eigen::Matrix4d T_base_camera = Eigen::Matrix4d::Identity();  ///< optical -> base
  double depth_min = 0.4, depth_max = 8.0;  ///< m; outside reads 0 (no measurement)

  /// A camera at height (m) looking along +x, pitched down by pitch and rolled by roll (rad).
  static Camera kinect(double height, double pitch = 0, double roll = 0);
};

enum class NoiseModel {
  None,
  Gaussian,  ///< range along the ray + N(0, sigma^2)
  Kinect,    ///< sigma(z) = sigma + 0.0019 (z - 0.4)^2, disparity quantisation, edge dropout
};

struct Noise {
  NoiseModel model = NoiseModel::None;
  double sigma = 0;        ///< m
  std::uint64_t seed = 0;  ///< the same seed gives the same image
};

struct Rendering {
  int width = 0, height = 0;
  std::vector<float> depth;          ///< m along the optical axis, row-major; 0 = none
  std::vector<std::int32_t> labels;  ///< make_label() of each pixel's hit (noise-free)
};

/// Ray casts every pixel against the scene (first hit), then applies the noise model.
Rendering render(const Scene& scene, const Camera& camera, const Noise& noise = {});

}  // namespace layerscan::sim
