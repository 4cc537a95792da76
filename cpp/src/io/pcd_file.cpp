// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/pcd_file.hpp"

#include <pcl/PCLPointField.h>
#include <pcl/io/lzf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace layerscan {

namespace {

template <typename T>
double load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

/// The number stored at p in a field value of the given datatype.
double read_value(const std::uint8_t* p, std::uint8_t datatype) {
  using F = pcl::PCLPointField;
  switch (datatype) {
    case F::INT8:
      return load<std::int8_t>(p);
    case F::UINT8:
      return load<std::uint8_t>(p);
    case F::INT16:
      return load<std::int16_t>(p);
    case F::UINT16:
      return load<std::uint16_t>(p);
    case F::INT32:
      return load<std::int32_t>(p);
    case F::UINT32:
      return load<std::uint32_t>(p);
    case F::FLOAT32:
      return load<float>(p);
    case F::FLOAT64:
      return load<double>(p);
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

/// Text of a file for an error message: printable ASCII only, at most 24 characters.
std::string shown(const std::string& text) {
  std::string out;
  for (const char ch : text.substr(0, 24))
    out += std::isprint(static_cast<unsigned char>(ch)) ? ch : '?';
  return out;
}

[[noreturn]] void bad(const std::string& path, const std::string& why) {
  throw std::runtime_error(path + ": not a readable .pcd file (" + why + ")");
}

/// One field of a point as the header declares it.
struct Field {
  std::string name;
  std::uint8_t datatype;  ///< pcl::PCLPointField's
  std::size_t size, count, offset;
};

/// The layout a checked header declares.
struct Layout {
  std::vector<Field> fields;
  std::size_t width = 0, height = 0, points = 0, point_step = 0;
  std::string data;
  std::uint64_t data_at = 0;  ///< file offset of the first byte after the DATA line
};

std::uint8_t datatype_of(const std::string& type, std::size_t size) {
  using F = pcl::PCLPointField;
  if (type == "F") return size == 8 ? F::FLOAT64 : F::FLOAT32;
  if (type == "I") return size == 1 ? F::INT8 : size == 2 ? F::INT16 : F::INT32;
  return size == 1 ? F::UINT8 : size == 2 ? F::UINT16 : F::UINT32;
}

using Keys = std::map<std::string, std::vector<std::string>>;

/// The header's lines up to DATA (f is left after it), each key known to the format, once.
Keys header_keys(const std::string& path, std::ifstream& f) {
  Keys keys;
  std::string line, data;
  for (int n = 0; n < 64 && data.empty() && std::getline(f, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    // PCL's reader crashed on a header line it does not know (seen: a misspelled VERSION).
    static const std::set<std::string> known = {"VERSION",   "FIELDS", "COLUMNS", "SIZE",
                                                "TYPE",      "COUNT",  "WIDTH",   "HEIGHT",
                                                "VIEWPOINT", "POINTS", "DATA"};
    if (!known.count(key)) bad(path, "unknown header line '" + shown(key) + "'");
    if (keys.count(key)) bad(path, "a second " + shown(key) + " line");
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    if (key == "VIEWPOINT") {  // seven numbers (others crashed PCL's reader)
      if (values.size() != 7) bad(path, "VIEWPOINT needs 7 numbers");
      for (const auto& v : values) {
        std::size_t used = 0;
        double x = 0;
        try {
          x = std::stod(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != v.size() || !std::isfinite(x))
          bad(path, "bad VIEWPOINT value '" + shown(v) + "'");
      }
    }
    if (key == "DATA") data = values.empty() ? "?" : values[0];
    keys[key] = values;
  }
  return keys;
}

void check_data_size(const std::string& path, std::ifstream& f, const Layout& layout);

/// Checks the header (and the data's size) and returns the layout it declares. The file is
/// read by this module alone: PCL's reader crashed (segfaults, use-after-free) on headers that
/// are a little off, which the fuzzer found one after the other.
Layout check_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  Keys keys = header_keys(path, f);
  const std::string data = keys.count("DATA") && !keys["DATA"].empty() ? keys["DATA"][0] : "";
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!keys.count(k)) bad(path, std::string("no ") + k + " line in the header");
  if (keys.count("VERSION")) {
    const auto& v = keys["VERSION"];
    if (v.size() != 1 || v[0].find_first_not_of("0123456789.") != std::string::npos)
      bad(path, "bad VERSION");
  }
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
      bad(path, std::string("bad ") + what + " '" + shown(text) + "'");
    }
  };
  std::uint64_t point_size = 0;
  Layout layout;
  for (std::size_t i = 0; i < n_fields; ++i) {
    const auto size = number(keys["SIZE"][i], "SIZE");
    const auto count = keys.count("COUNT") ? number(keys["COUNT"][i], "COUNT") : 1;
    const std::string& type = keys["TYPE"][i];
    // Sizes PCL reads: F 4 or 8; I and U 1, 2 or 4 (others crashed its reader).
    const bool usable = (type == "F" && (size == 4 || size == 8)) ||
                        ((type == "I" || type == "U") && (size == 1 || size == 2 || size == 4));
    if (!usable || count == 0 || count > 4096)
      bad(path, "field '" + shown(fields[i]) + "' has an unusable SIZE, TYPE or COUNT");
    for (const char ch : fields[i])
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'))
        bad(path, "field name '" + shown(fields[i]) + "' is not a name");
    layout.fields.push_back({fields[i], datatype_of(type, size), size, count, point_size});
    point_size += size * count;
  }
  const auto width = number(keys["WIDTH"].empty() ? "" : keys["WIDTH"][0], "WIDTH");
  const auto height = number(keys["HEIGHT"].empty() ? "" : keys["HEIGHT"][0], "HEIGHT");
  const auto points = number(keys["POINTS"].empty() ? "" : keys["POINTS"][0], "POINTS");
  if (width * height != points || points > (1ull << 31)) bad(path, "WIDTH x HEIGHT is not POINTS");
  const std::uint64_t at = static_cast<std::uint64_t>(f.tellg());
  layout.width = width;
  layout.height = height;
  layout.points = points;
  layout.point_step = point_size;
  layout.data = data;
  layout.data_at = at;
  if (data != "ascii") check_data_size(path, f, layout);
  return layout;
}

/// The binary data is all there (compressed: its sizes agree with the header).
void check_data_size(const std::string& path, std::ifstream& f, const Layout& layout) {
  const std::uint64_t at = layout.data_at, points = layout.points, point_size = layout.point_step;
  const std::string& data = layout.data;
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

/// Stores the number v into a field value of the given datatype at p.
void write_value(std::uint8_t* p, std::uint8_t datatype, double v) {
  using F = pcl::PCLPointField;
  auto put = [&](auto x) { std::memcpy(p, &x, sizeof x); };
  auto clamp = [&](double lo, double hi) { return std::isfinite(v) ? std::clamp(v, lo, hi) : 0.0; };
  switch (datatype) {
    case F::INT8:
      put(static_cast<std::int8_t>(clamp(-128, 127)));
      break;
    case F::UINT8:
      put(static_cast<std::uint8_t>(clamp(0, 255)));
      break;
    case F::INT16:
      put(static_cast<std::int16_t>(clamp(-32768, 32767)));
      break;
    case F::UINT16:
      put(static_cast<std::uint16_t>(clamp(0, 65535)));
      break;
    case F::INT32:
      put(static_cast<std::int32_t>(clamp(-2147483648.0, 2147483647.0)));
      break;
    case F::UINT32:
      put(static_cast<std::uint32_t>(clamp(0, 4294967295.0)));
      break;
    case F::FLOAT64:
      put(v);
      break;
    default:
      put(static_cast<float>(v));
      break;
  }
}

/// The points, row-major (point_step bytes each), from the data after the header.
std::vector<std::uint8_t> read_body(const std::string& path, const Layout& l) {
  std::ifstream f(path, std::ios::binary);
  f.seekg(static_cast<std::streamoff>(l.data_at));
  std::vector<std::uint8_t> rows(l.points * l.point_step);
  if (l.data == "binary") {
    if (!f.read(reinterpret_cast<char*>(rows.data()), static_cast<std::streamsize>(rows.size())))
      bad(path, "the binary data is cut short");
    return rows;
  }
  if (l.data == "binary_compressed") {
    std::uint32_t sizes[2];
    f.read(reinterpret_cast<char*>(sizes), sizeof sizes);
    std::vector<char> packed(sizes[0]), plain(sizes[1]);
    if (!f.read(packed.data(), static_cast<std::streamsize>(packed.size())))
      bad(path, "the compressed data is cut short");
    if (!plain.empty() &&
        pcl::lzfDecompress(packed.data(), sizes[0], plain.data(), sizes[1]) != sizes[1])
      bad(path, "the compressed data does not decompress to its size");
    // Stored field by field (all points' values of a field, then the next field).
    std::size_t at = 0;
    for (const auto& fd : l.fields) {
      const std::size_t bytes = fd.size * fd.count;
      for (std::size_t i = 0; i < l.points; ++i, at += bytes)
        std::memcpy(&rows[i * l.point_step + fd.offset], &plain[at], bytes);
    }
    return rows;
  }
  // ascii: whitespace-separated numbers, point after point, field after field.
  std::string token;
  for (std::size_t i = 0; i < l.points; ++i)
    for (const auto& fd : l.fields)
      for (std::size_t c = 0; c < fd.count; ++c) {
        if (!(f >> token)) bad(path, "the ascii data is cut short");
        char* end = nullptr;
        const double v = std::strtod(token.c_str(), &end);
        if (end != token.c_str() + token.size())
          bad(path, "bad number '" + shown(token) + "' in the data");
        write_value(&rows[i * l.point_step + fd.offset + c * fd.size], fd.datatype, v);
      }
  return rows;
}

}  // namespace

PcdFile read_pcd(const std::string& path) {
  if (!std::ifstream(path).good()) throw std::runtime_error(path + ": no such readable file");
  const Layout layout = check_header(path);
  const std::vector<std::uint8_t> rows = read_body(path, layout);
  const std::size_t n = layout.points, step = layout.point_step;
  const Field* axes[3] = {nullptr, nullptr, nullptr};
  PcdFile out;
  out.width = static_cast<int>(layout.width);
  out.height = static_cast<int>(layout.height);
  for (const auto& f : layout.fields) {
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
        column[i] = read_value(&rows[i * step + f.offset], f.datatype);
    }
  }
  if (!axes[0] || !axes[1] || !axes[2]) throw std::runtime_error(path + ": no x, y, z fields");
  out.xyz.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      out.xyz[3 * i + a] =
          static_cast<float>(read_value(&rows[i * step + axes[a]->offset], axes[a]->datatype));
  return out;
}

}  // namespace layerscan
