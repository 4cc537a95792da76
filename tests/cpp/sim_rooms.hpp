// SPDX-License-Identifier: BSD-3-Clause
// A simulated room for the C++ tests and benchmarks that need a realistic depth frame.
#pragma once

#include "layerscan/sim/scene.hpp"

namespace sim_rooms {

/// A 7.5 x 6 m room seen from x = 0: four walls, two boxes (0.8 and 1.3 m high) and a pillar.
inline layerscan::sim::Scene furnished_room() {
  layerscan::sim::Scene s;
  const Eigen::Vector2d c[] = {{-0.5, -3}, {7, -3}, {7, 3}, {-0.5, 3}};
  for (int i = 0; i < 4; ++i) s.walls.push_back({c[i], c[(i + 1) % 4], 2.5});
  layerscan::sim::Box box;
  box.center = {2.2, -0.8};
  box.size = {0.6, 0.5};
  box.yaw = 0.4;
  box.height = 0.8;
  s.boxes.push_back(box);
  box.center = {4.0, 1.2};
  box.yaw = -0.2;
  box.height = 1.3;
  s.boxes.push_back(box);
  s.cylinders.push_back({{3.0, 0.3}, 0.25, 1.1});
  return s;
}

}  // namespace sim_rooms
