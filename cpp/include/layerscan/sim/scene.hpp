// SPDX-License-Identifier: BSD-3-Clause
// Indoor scenes for the simulator: vertical walls, boxes and cylinders standing on the floor
// (base frame, metres, radians; every object spans 0 <= z <= height).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "layerscan/depth_image.hpp"

namespace layerscan::sim {

/// A vertical planar segment from start to end.
struct Wall {
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();
  double height = 2.5;
};

/// A box of footprint size (length along its yaw direction, width across) turned by yaw.
struct Box {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size = Eigen::Vector2d::Ones();
  double yaw = 0;
  double height = 1.0;
  /// Footprint corners, counter-clockwise.
  std::vector<Eigen::Vector2d> corners() const;
};

struct Cylinder {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.2;
  double height = 1.0;
};

struct Scene {
  std::vector<Wall> walls;
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  bool floor = true;   ///< the plane z = 0
  double ceiling = 0;  ///< m, height of a ceiling plane; 0 = none
};

/// What a pixel hit: kind, index in the scene's list, face (box sides 0-3 from corner i to
/// i+1, 4 = top; cylinder 0 = side, 1 = top; walls 0).
enum class HitKind : std::uint8_t {
  None = 0,
  Wall = 1,
  Box = 2,
  Cylinder = 3,
  Floor = 4,
  Ceiling = 5
};

/// label = kind << 24 | index << 8 | face; 0 where nothing was hit.
inline std::int32_t make_label(HitKind kind, int index, int face) {
  return static_cast<std::int32_t>(static_cast<unsigned>(kind) << 24 |
                                   static_cast<unsigned>(index) << 8 | static_cast<unsigned>(face));
}
/// The parts of a label.
inline HitKind label_kind(std::int32_t label) {
  return static_cast<HitKind>(static_cast<unsigned>(label) >> 24);
}
inline int label_index(std::int32_t label) {
  return (static_cast<unsigned>(label) >> 8) & 0xFFFF;
}
inline int label_face(std::int32_t label) {
  return static_cast<unsigned>(label) & 0xFF;
}

}  // namespace layerscan::sim
