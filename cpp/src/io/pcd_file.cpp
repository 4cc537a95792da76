// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/pcd_file.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace layerscan {

namespace {

double read_value(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

std::size_t size_of(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 4;
  }
}

[[noreturn]] void bad(const std::string& path, const std::string& why) {
  throw std::runtime_error(path + ": not a readable .pcd file (" + why + ")");
}

/// Checks the header (and, for binary data, the data's size) before PCL reads the file: PCL's
/// reader crashed on a file that is not a .pcd at all.
void check_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::map<std::string, std::vector<std::string>> keys;
  std::string line, data;
  for (int n = 0; n < 64 && data.empty() && std::getline(f, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    if (key == "DATA") data = values.empty() ? "?" : values[0];
    keys[key] = values;
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!keys.count(k)) bad(path, std::string("no ") + k + " line in the header");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    bad(path, "DATA must be ascii, binary or binary_compressed");
  const auto& fields = keys["FIELDS"];
  const std::size_t n_fields = fields.size();
  if (n_fields == 0 || keys["SIZE"].size() != n_fields || keys["TYPE"].size() != n_fields ||
      (keys.count("COUNT") && keys["COUNT"].size() != n_fields))
    bad(path, "FIELDS, SIZE, TYPE and COUNT disagree");
  auto number = [&](const std::string& text, const char* what) {
    try {
      std::size_t used = 0;
      const long long v = std::stoll(text, &used);
      if (used != text.size() || v < 0) throw std::invalid_argument(what);
      return static_cast<std::uint64_t>(v);
    } catch (const std::exception&) {
      bad(path, std::string("bad ") + what + " '" + text + "'");
    }
  };
  std::uint64_t point_size = 0;
  for (std::size_t i = 0; i < n_fields; ++i) {
    const auto size = number(keys["SIZE"][i], "SIZE");
    const auto count = keys.count("COUNT") ? number(keys["COUNT"][i], "COUNT") : 1;
    const std::string& type = keys["TYPE"][i];
    if (!(size == 1 || size == 2 || size == 4 || size == 8) ||
        (type != "I" && type != "U" && type != "F") || count == 0 || count > 4096)
      bad(path, "field '" + fields[i] + "' has an unusable SIZE, TYPE or COUNT");
    point_size += size * count;
  }
  const auto width = number(keys["WIDTH"].empty() ? "" : keys["WIDTH"][0], "WIDTH");
  const auto height = number(keys["HEIGHT"].empty() ? "" : keys["HEIGHT"][0], "HEIGHT");
  const auto points = number(keys["POINTS"].empty() ? "" : keys["POINTS"][0], "POINTS");
  if (width * height != points || points > (1ull << 31)) bad(path, "WIDTH x HEIGHT is not POINTS");
  if (data == "ascii") return;
  const std::uint64_t at = static_cast<std::uint64_t>(f.tellg());
  f.seekg(0, std::ios::end);
  const std::uint64_t size = static_cast<std::uint64_t>(f.tellg());
  if (data == "binary" && size < at + points * point_size)
    bad(path, "the binary data is cut short");
  if (data == "binary_compressed") {
    std::uint32_t sizes[2] = {0, 0};
    f.seekg(static_cast<std::streamoff>(at));
    if (!f.read(reinterpret_cast<char*>(sizes), sizeof sizes) || size < at + 8 + sizes[0] ||
        sizes[1] != points * point_size)
      bad(path, "the compressed data is cut short or of the wrong size");
  }
}

}  // namespace

PcdFile read_pcd(const std::string& path) {
  if (!std::ifstream(path).good()) throw std::runtime_error(path + ": no such readable file");
  check_header(path);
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
    if (f.name == "x")
      axes[0] = &f;
    else if (f.name == "y")
      axes[1] = &f;
    else if (f.name == "z")
      axes[2] = &f;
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
