// SPDX-License-Identifier: BSD-3-Clause
// Reading a fuzzer's bytes as numbers, for the harnesses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace layerscan::fuzz {

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T take(T fallback = T{}) {
    if (size_ - pos_ < sizeof(T)) return fallback;
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::size_t left() const { return size_ - pos_; }
  const std::uint8_t* rest() const { return data_ + pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace layerscan::fuzz
