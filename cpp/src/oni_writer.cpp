// SPDX-License-Identifier: BSD-3-Clause
// The .oni layout (little-endian, packed): a 24-byte file header, then records of a 28-byte
// header (magic "NIR\0", type, node id, fields size including the header, payload size, the
// previous record of the kind) with their fields and payload.
#include "layerscan/oni_writer.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace layerscan {

namespace {

constexpr std::uint32_t kMagic = 0x0052494E;
constexpr std::uint32_t kInt = 0x03, kGeneral = 0x06, kNodeRemoved = 0x07, kDataBegin = 0x08,
                        kStateReady = 0x09, kNewData = 0x0A, kEnd = 0x0B, kNodeAdded = 0x0D,
                        kSeekTable = 0x0E;
constexpr std::uint32_t kNodeId = 1;
constexpr std::int32_t kDepthNode = 2;
constexpr std::uint64_t kPixelFormatDepth1mm = 100;
constexpr std::size_t kHeader = 28;

template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string counted(const std::string& text) {
  std::string s;
  put<std::uint32_t>(s, static_cast<std::uint32_t>(text.size() + 1));
  s += text;
  s += '\0';
  return s;
}

std::string file_header(std::uint64_t max_timestamp) {
  std::string s = "NI10";
  put<std::uint8_t>(s, 1);
  put<std::uint8_t>(s, 0);
  put<std::uint16_t>(s, 1);
  put<std::uint32_t>(s, 0);
  put<std::uint64_t>(s, max_timestamp);
  put<std::uint32_t>(s, kNodeId);
  return s;
}

std::string node_added(std::uint32_t frames, std::uint64_t min_ts, std::uint64_t max_ts,
                       std::uint64_t seek) {
  std::string s = counted("Depth");
  put<std::int32_t>(s, kDepthNode);
  std::uint32_t codec;
  std::memcpy(&codec, "NONE", 4);
  put<std::uint32_t>(s, codec);
  put<std::uint32_t>(s, frames);
  put<std::uint64_t>(s, min_ts);
  put<std::uint64_t>(s, max_ts);
  put<std::uint64_t>(s, seek);
  return s;
}

std::string data_begin(std::uint32_t frames, std::uint64_t max_ts) {
  std::string s;
  put<std::uint32_t>(s, frames);
  put<std::uint64_t>(s, max_ts);
  return s;
}

}  // namespace

OniWriter::OniWriter(const std::string& path, int width, int height, int fps, double hfov,
                     double vfov)
    : path_(path), width_(width), height_(height), fps_(fps) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
    throw std::invalid_argument("size: width and height must be positive");
  if (fps <= 0) throw std::invalid_argument("fps: must be positive");
  const bool fov = hfov != 0 || vfov != 0;
  if (fov && !(hfov > 0 && hfov < M_PI && vfov > 0 && vfov < M_PI))
    throw std::invalid_argument("fov: hfov and vfov must lie in (0, pi)");
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  const std::string head = file_header(0);
  write(head.data(), head.size());
  node_added_at_ = record(kNodeAdded, node_added(0, 0, 0, 0));
  std::string mode;
  put<std::uint32_t>(mode, static_cast<std::uint32_t>(width));
  put<std::uint32_t>(mode, static_cast<std::uint32_t>(height));
  put<std::uint32_t>(mode, static_cast<std::uint32_t>(fps));
  property(kGeneral, "xnMapOutputMode", mode);
  property(kGeneral, "xnCropping", std::string(12, '\0'));  // i32 off + 4 x u16: required
  if (fov) {  // without it a player reports no field of view
    std::string f;
    put<double>(f, hfov);
    put<double>(f, vfov);
    property(kGeneral, "xnFOV", f);
  }
  std::string v;
  put<std::uint64_t>(v, kPixelFormatDepth1mm);
  property(kInt, "oniPixelFormat", v);
  v.clear();
  put<std::uint64_t>(v, 10000);
  property(kInt, "xnDeviceMaxDepth", v);
  v.clear();
  put<std::uint64_t>(v, 0);
  property(kInt, "xnMirror", v);
  record(kStateReady, "");
  data_begin_at_ = record(kDataBegin, data_begin(0, 0));
}

OniWriter::~OniWriter() {
  try {
    close();
  } catch (...) {
    if (file_) std::fclose(file_);
  }
}

void OniWriter::write(const void* data, std::size_t size) {
  if (size && std::fwrite(data, 1, size, file_) != size)
    throw std::runtime_error("writing '" + path_ + "' failed: " + std::strerror(errno));
}

long OniWriter::record(std::uint32_t kind, const std::string& fields, const void* payload,
                       std::size_t payload_size, std::uint64_t undo) {
  const long at = std::ftell(file_);
  std::string h;
  put<std::uint32_t>(h, kMagic);
  put<std::uint32_t>(h, kind);
  put<std::uint32_t>(h, kNodeId);
  put<std::uint32_t>(h, static_cast<std::uint32_t>(kHeader + fields.size()));
  put<std::uint32_t>(h, static_cast<std::uint32_t>(payload_size));
  put<std::uint64_t>(h, undo);
  write(h.data(), h.size());
  write(fields.data(), fields.size());
  write(payload, payload_size);
  return at;
}

void OniWriter::property(std::uint32_t kind, const std::string& name, const std::string& value) {
  std::string fields = counted(name);
  put<std::uint32_t>(fields, static_cast<std::uint32_t>(value.size()));
  record(kind, fields + value);
}

void OniWriter::add(const std::uint16_t* depth, std::int64_t timestamp_us) {
  if (!file_) throw std::runtime_error("the recording '" + path_ + "' is closed");
  const std::size_t n = frames_.size();
  const std::int64_t ts =
      timestamp_us < 0 ? std::llround(static_cast<double>(n) * 1e6 / fps_) : timestamp_us;
  if (!frames_.empty() && ts <= frames_.back().first)
    throw std::invalid_argument("timestamp_us: timestamps must increase");
  std::string fields;
  put<std::uint64_t>(fields, static_cast<std::uint64_t>(ts));
  put<std::uint32_t>(fields, static_cast<std::uint32_t>(n + 1));
  const long at = record(kNewData, fields, depth,
                         static_cast<std::size_t>(width_) * height_ * sizeof(std::uint16_t),
                         static_cast<std::uint64_t>(last_new_data_));
  last_new_data_ = at;
  frames_.emplace_back(ts, at);
  std::fflush(file_);  // what was captured is on disk even if the process dies
}

void OniWriter::close() {
  if (!file_) return;
  const auto n = static_cast<std::uint32_t>(frames_.size());
  const std::uint64_t min_ts = n ? static_cast<std::uint64_t>(frames_.front().first) : 0;
  const std::uint64_t max_ts = n ? static_cast<std::uint64_t>(frames_.back().first) : 0;
  record(kNodeRemoved, "");
  const long seek_at = std::ftell(file_);
  std::string table;
  table.reserve((n + 1) * 20);
  put<std::uint64_t>(table, 0);
  put<std::uint32_t>(table, 0);
  put<std::uint64_t>(table, 0);
  for (const auto& [ts, at] : frames_) {
    put<std::uint64_t>(table, static_cast<std::uint64_t>(ts));
    put<std::uint32_t>(table, 0);
    put<std::uint64_t>(table, static_cast<std::uint64_t>(at));
  }
  record(kSeekTable, "", table.data(), table.size());
  record(kEnd, "");
  const std::string head = file_header(max_ts);
  std::fseek(file_, 0, SEEK_SET);
  write(head.data(), head.size());
  const std::string node =
      node_added(n, min_ts, max_ts, n ? static_cast<std::uint64_t>(seek_at) : 0);
  std::fseek(file_, node_added_at_ + static_cast<long>(kHeader), SEEK_SET);
  write(node.data(), node.size());
  const std::string begin = data_begin(n, max_ts);
  std::fseek(file_, data_begin_at_ + static_cast<long>(kHeader), SEEK_SET);
  write(begin.data(), begin.size());
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0)
    throw std::runtime_error("closing '" + path_ + "' failed: " + std::strerror(errno));
}

}  // namespace layerscan
