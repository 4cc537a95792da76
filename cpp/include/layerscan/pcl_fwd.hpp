// SPDX-License-Identifier: BSD-3-Clause
// The PCL types the public headers name, declared only: users of layerscan need not see PCL's
// headers (the installed package does not pass PCL's include paths on).
#pragma once

namespace pcl {
struct PointXYZ;
template <typename PointT>
class PointCloud;
}  // namespace pcl
