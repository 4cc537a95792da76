// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/pcd_file.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace layerscan {

namespace {

double read_value(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

std::size_t size_of(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16: case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 4;
  }
}

}  // namespace

PcdFile read_pcd(const std::string& path) {
  if (!std::ifstream(path).good()) throw std::runtime_error(path + ": no such readable file");
  pcl::PCLPointCloud2 cloud;
  const auto verbosity = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // the error is ours to report
  int status = -1;
  try {
    status = pcl::io::loadPCDFile(path, cloud);
  } catch (const std::exception& e) {
    pcl::console::setVerbosityLevel(verbosity);
    throw std::runtime_error(path + ": not a readable .pcd file (" + e.what() + ")");
  }
  pcl::console::setVerbosityLevel(verbosity);
  if (status < 0) throw std::runtime_error(path + ": not a readable .pcd file");
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (cloud.point_step == 0 || cloud.data.size() < n * cloud.point_step)
    throw std::runtime_error(path + ": truncated .pcd data");
  const pcl::PCLPointField* axes[3] = {nullptr, nullptr, nullptr};
  PcdFile out;
  out.width = static_cast<int>(cloud.width);
  out.height = static_cast<int>(cloud.height);
  for (const auto& f : cloud.fields) {
    if (f.offset + size_of(f.datatype) * std::max<std::uint32_t>(f.count, 1) > cloud.point_step)
      throw std::runtime_error(path + ": field '" + f.name + "' lies outside the point");
    if (f.name == "x") axes[0] = &f;
    else if (f.name == "y") axes[1] = &f;
    else if (f.name == "z") axes[2] = &f;
    else if (f.count == 1 && f.name != "_") {
      auto& column = out.fields[f.name];
      column.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        column[i] = read_value(&cloud.data[i * cloud.point_step + f.offset], f.datatype);
    }
  }
  if (!axes[0] || !axes[1] || !axes[2]) throw std::runtime_error(path + ": no x, y, z fields");
  out.xyz.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      out.xyz[3 * i + a] = static_cast<float>(
          read_value(&cloud.data[i * cloud.point_step + axes[a]->offset], axes[a]->datatype));
  return out;
}

}  // namespace layerscan
