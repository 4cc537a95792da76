// SPDX-License-Identifier: BSD-3-Clause
// Writing OpenNI2 .oni recordings of uint16 depth frames without a device (container version
// 1.0.1.0, uncompressed 'NONE' codec). OpenNI2's OniFile driver plays them, so a recording made
// here runs through the same capture path as a Kinect.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace layerscan {

class OniWriter {
 public:
  /// Creates path; hfov, vfov (rad) are stored for the player to derive the intrinsics from
  /// (0, 0: none). Throws std::invalid_argument for bad sizes, std::runtime_error when the file
  /// cannot be written.
  OniWriter(const std::string& path, int width, int height, int fps = 30, double hfov = 0,
            double vfov = 0);
  ~OniWriter();  ///< closes (the recording is playable)
  OniWriter(const OniWriter&) = delete;
  OniWriter& operator=(const OniWriter&) = delete;

  /// Appends a frame of width x height millimetres (row-major, 0 = none). Timestamps (us)
  /// must increase; a negative one means "the frame's place at fps".
  void add(const std::uint16_t* depth, std::int64_t timestamp_us = -1);
  /// Writes the trailer and the frame count; a second call does nothing.
  void close();

  int frame_count() const { return static_cast<int>(frames_.size()); }
  std::int64_t last_timestamp() const { return frames_.empty() ? -1 : frames_.back().first; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  long record(std::uint32_t kind, const std::string& fields, const void* payload = nullptr,
              std::size_t payload_size = 0, std::uint64_t undo = 0);
  void property(std::uint32_t kind, const std::string& name, const std::string& value);
  void write(const void* data, std::size_t size);

  std::string path_;
  std::FILE* file_ = nullptr;
  int width_, height_, fps_;
  std::vector<std::pair<std::int64_t, long>> frames_;  ///< (timestamp us, record offset)
  long node_added_at_ = 0, data_begin_at_ = 0, last_new_data_ = 0;
};

}  // namespace layerscan
