// SPDX-License-Identifier: BSD-3-Clause
// Per-thread memory of segmentation: a bump allocator for the temporaries of one layer (runs,
// gaps, fits) and the per-frame buffers, all kept from one scan to the next, so that in steady
// state a frame takes nothing from the heap (tests/cpp/test_allocations.cpp counts it).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <vector>

#include "layerscan/breakpoints.hpp"
#include "layerscan/config.hpp"
#include "layerscan/curvature.hpp"

namespace layerscan {

/// One thread's scratch memory. Allocations are bumped off one block; everything is given
/// back at once when the outermost ScratchScope ends. A scan that needs more than the block
/// holds takes another block from the heap; the next rewind merges them into one big enough
/// block, so that the same work fits without the heap from then on.
class ScratchArena {
 public:
  static ScratchArena& local() {
    thread_local ScratchArena arena;
    return arena;
  }

  void* allocate(std::size_t bytes, std::size_t align) {
    for (;;) {
      if (!blocks_.empty()) {
        Block& b = blocks_.back();
        const std::size_t at = (b.used + align - 1) / align * align;
        if (at + bytes <= b.size) {
          b.used = at + bytes;
          return b.data.get() + at;
        }
      }
      const std::size_t last = blocks_.empty() ? 0 : blocks_.back().size;
      add_block(std::max({bytes + align, 2 * last, kFirstBlock}));
    }
  }

  /// Gives back the latest allocation if p is it (a vector that grows leaves its old storage
  /// behind otherwise); any other pointer stays allocated until the rewind.
  void deallocate(void* p, std::size_t bytes) {
    if (blocks_.empty()) return;
    Block& b = blocks_.back();
    if (static_cast<std::byte*>(p) + bytes == b.data.get() + b.used)
      b.used = static_cast<std::size_t>(static_cast<std::byte*>(p) - b.data.get());
  }

  /// At least bytes in one block from now on (called outside any scope, before the first scan).
  void reserve(std::size_t bytes) {
    if (depth > 0 || capacity() >= bytes) return;
    blocks_.clear();
    add_block(bytes);
  }

  /// Called when the outermost scope ends: nothing allocated is in use any more.
  void rewind() {
    if (blocks_.size() > 1) {  // grown during this scope: one block of the total from now on
      const std::size_t total = capacity();
      blocks_.clear();
      add_block(total);
    }
    if (!blocks_.empty()) blocks_.back().used = 0;
  }

  int depth = 0;  ///< open ScratchScopes on this thread

  static constexpr std::size_t kFirstBlock = 64 * 1024;

 private:
  std::size_t capacity() const {
    std::size_t total = 0;
    for (const Block& b : blocks_) total += b.size;
    return total;
  }
  struct Block {
    std::unique_ptr<std::byte[]> data;
    std::size_t size = 0, used = 0;
  };
  void add_block(std::size_t size) {
    blocks_.push_back({std::unique_ptr<std::byte[]>(new std::byte[size]), size, 0});
  }
  std::vector<Block> blocks_;
};

/// Marks the span in which scratch memory is used: the entry points of segmentation open one;
/// memory is given back when the outermost one on the thread closes.
class ScratchScope {
 public:
  ScratchScope() { ++ScratchArena::local().depth; }
  ~ScratchScope() {
    ScratchArena& arena = ScratchArena::local();
    if (--arena.depth == 0) arena.rewind();
  }
  ScratchScope(const ScratchScope&) = delete;
  ScratchScope& operator=(const ScratchScope&) = delete;
};

/// A std::allocator stand-in drawing from this thread's ScratchArena; only for temporaries
/// that die within the ScratchScope they were made in.
template <typename T>
struct ScratchAllocator {
  using value_type = T;
  ScratchAllocator() noexcept = default;
  template <typename U>
  ScratchAllocator(const ScratchAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(ScratchArena::local().allocate(n * sizeof(T), alignof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    ScratchArena::local().deallocate(p, n * sizeof(T));
  }
  template <typename U>
  bool operator==(const ScratchAllocator<U>&) const noexcept {
    return true;
  }
  template <typename U>
  bool operator!=(const ScratchAllocator<U>&) const noexcept {
    return false;
  }
};

template <typename T>
using scratch_vector = std::vector<T, ScratchAllocator<T>>;

/// The per-frame buffers of one thread's segmentation, their capacity kept from scan to scan.
struct SegmentationScratch {
  std::vector<Eigen::Vector2d> dirs, points, filtered;  ///< describe_layer
  double dirs_angle_min = NAN, dirs_increment = NAN;    ///< the grid dirs were made for
  std::vector<float> window, medians;                   ///< its median filter
  std::vector<Cluster> clusters;
  std::vector<double> steps;         ///< distances between neighbouring readings (the detector's)
  std::vector<std::uint8_t> breaks;  ///< ... and where they jump (detect_clusters)
  Curvature curvature;
  ExtractorConfig measured;              ///< the config with the scan's own noise
  Scan deinterlaced;                     ///< the scan with its interlaced sweeps' offsets out
  std::vector<double> sweep_offsets;     ///< ... their offsets per block (deinterlace)
  std::vector<double> sweep_deviations;  ///< ... each reading's from the sweeps' mean
  std::vector<double> arc;  ///< adaptive_curvature: length along the scan (kCurvaturePad around)
  std::vector<double> arc_steps;  ///< ... the steps between neighbours it is summed from
  std::vector<double> xs, ys;  ///< ... the readings' coordinates for its vector kernel (the same)
  std::vector<double> excess_f, excess_b;  ///< ... eq. 1's noise allowance per reading and side
  std::vector<double> deviation, deviation_grouped;        ///< estimate_noise: per reading at most
  std::vector<std::int32_t> deviation_bin;                 ///< ... each deviation's metre of range
  std::vector<double> deviation_r2, deviation_r2_grouped;  ///< ... and its squared range
  std::vector<double> select_b, select_c;   ///< ... and the work space of their medians
  std::vector<std::size_t> bin_run_starts;  ///< ... and where their runs of one bin start
  std::vector<Eigen::Vector2d> both;        ///< merge_across_clusters: two lines' readings
};

/// Scans of up to this many readings have their memory reserved in full (a config may ask for a
/// million readings: longer scans grow the buffers as they need instead).
constexpr std::size_t kReservedReadings = 16384;

/// Readable values adaptive_curvature keeps before and after a scan's readings in its buffers
/// (its vector kernels load eight windows at once, some past a cluster's end, and kappa_avx512
/// the sixteen readings from k_min past a block of eight).
constexpr std::size_t kCurvaturePad = 16;
/// Values of room past a scan's readings in estimate_noise's per-reading buffers (deviation,
/// deviation_bin, deviation_r2): its vector kernel stores eight values at a time whole.
constexpr std::size_t kDeviationSlack = 8;

/// This thread's segmentation buffers.
SegmentationScratch& segmentation_scratch();

/// Reserves this thread's segmentation memory (buffers and scratch arena) for scans of
/// `readings` readings under config, to the most such a scan can need, so that no scan takes
/// heap memory afterwards, whatever it holds. The Extractor calls it on each of its threads.
void reserve_segmentation_scratch(const ExtractorConfig& config, int readings);

}  // namespace layerscan
