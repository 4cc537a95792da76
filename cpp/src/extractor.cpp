// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/extractor.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <list>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>

#include "cloud_projection.hpp"
#include "depth_projection.hpp"
#include "layerscan/pose_sanity.hpp"
#include "layerscan/range_cut.hpp"
#include "layerscan/segmentation.hpp"
#include "layerscan/virtual_laser.hpp"
#include "passthrough_slicer.hpp"
#include "scratch.hpp"
#include "thread_pool.hpp"

namespace layerscan {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kCheckStep = 16;  // pixels between the samples of the pose checks, both ways
constexpr std::size_t kCloudSamples = 4096;  // points a cloud's pose check samples

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

/// The kinds of warning an Extractor reports once each (Description::warnings).
enum WarningKind : unsigned { kPose = 1, kNoReadings = 2, kBelowGround = 4, kRangeCut = 8 };
/// The kinds a frame's sparse sample checks.
constexpr unsigned kFrameChecks = kNoReadings | kBelowGround | kRangeCut;

struct Extractor::Impl {
  explicit Impl(const ExtractorConfig& c) : binner(c), pool(c.num_threads) {}
  /// True the first time kind is raised by this extractor.
  bool first(WarningKind kind) { return (warned.fetch_or(kind) & kind) == 0; }
  bool all_warned(unsigned kinds) const { return (warned.load() & kinds) == kinds; }
  /// The range cut to sample this frame: every kCutEvery-th frame's (the first's too) until it
  /// was reported (a far wall stays in view longer; most of its cost is a bearing per point).
  RangeCut* range_cut(const ExtractorConfig& c) {
    static constexpr unsigned kCutEvery = 8;
    thread_local RangeCut cut;  // per calling thread, its grid kept
    if (all_warned(kRangeCut) || frames_checked.fetch_add(1) % kCutEvery != 0) return nullptr;
    cut.reset(c);
    return &cut;
  }
  /// Appends the warnings of a frame's sparse sample: its points under the ground, and the
  /// layers' cells the range cut empties (cut, when this frame sampled it).
  void frame_warnings(const ExtractorConfig& c, const FrameCheck& check, const RangeCut* cut,
                      Description& out);
  /// The same for n points in the base frame (xyz as in process_points), until each kind of
  /// warning has been raised once.
  void cloud_warnings(const ExtractorConfig& c, const float* xyz, std::size_t n, std::size_t stride,
                      Description& out) {
    if (all_warned(kFrameChecks)) return;
    // About kCloudSamples points, spread over the cloud (all of a small one).
    const auto step = static_cast<int>(std::clamp<std::size_t>(n / kCloudSamples, 1, 256));
    RangeCut* cut = range_cut(c);
    const FrameCheck check = check_frame(xyz, n, stride, step, {}, cut);
    frame_warnings(c, check, cut, out);
  }

  /// The per-pixel constants of this camera and pose: cached, else computed in the memory of
  /// the oldest cached pose once kPoses are cached. Called under projector_mutex.
  DepthProjector& projector_for(const ExtractorConfig& c, const Intrinsics& intrinsics,
                                const Eigen::Matrix4d& T, int width, int height) {
    auto hit = std::find_if(projectors.begin(), projectors.end(), [&](const DepthProjector& p) {
      return p.matches(intrinsics, T, width, height);
    });
    if (hit != projectors.end()) {
      projectors.splice(projectors.begin(), projectors, hit);
    } else if (projectors.size() == kPoses) {
      projectors.splice(projectors.begin(), projectors, std::prev(projectors.end()));
      projectors.front().set_camera(intrinsics, T, width, height, &pool);
    } else {
      projectors.emplace_front(c, intrinsics, T, width, height, &pool);
    }
    return projectors.front();
  }

  std::atomic<unsigned> warned{0};
  std::atomic<unsigned> frames_checked{0};  // frames that reached the frame checks
  ScanBinner binner;
  ThreadPool pool;
  std::mutex projector_mutex;
  /// The per-pixel constants of the last poses (cameras), the most recent first.
  static constexpr std::size_t kPoses = 4;
  std::list<DepthProjector> projectors;
  std::vector<std::vector<float>> partial;  // per-worker ranges of the fused path
  std::vector<float> limits;                // per cell: the robust window's upper end
  std::vector<PackedPixels> packed;         // per worker: the binned pixels, for that window
  std::vector<WindowSums> window_sums;      // per worker
};

void Extractor::Impl::frame_warnings(const ExtractorConfig& c, const FrameCheck& check,
                                     const RangeCut* cut, Description& out) {
  if (check.valid == 0) return;
  const PoseLimits limits;
  if (check.below > limits.below_share * check.valid && first(kBelowGround)) {
    std::ostringstream s;
    s << 100 * check.below / check.valid << "% of the points lie more than " << limits.below_margin
      << " m below the ground: check the pitch sign, roll and height of the pose "
         "(estimate_floor finds them)";
    out.warn(WarningCause::input, s.str());
  }
  const int seen = cut ? cut->cells_seen() : 0, emptied = cut ? cut->cells_cut() : 0;
  if (seen >= RangeCut::kMinCells && emptied >= RangeCut::kWorthWarning * seen &&
      first(kRangeCut)) {
    std::ostringstream s;
    s << 100 * emptied / seen << "% of the layers' bearings see surfaces only at or beyond "
      << "range_max (" << c.range_max << " m): their readings read range_max and no landmark "
      << "reaches them; raise range_max to describe what lies farther";
    out.warn(WarningCause::range, s.str());
  }
  bool any = false;
  for (const auto& layer : out.layers)
    for (const auto nr : layer.scan.no_return) any |= nr == 0;
  if (!any && first(kNoReadings)) {
    std::ostringstream s;
    s << "no point falls in any layer (" << c.layer_heights.front() << " to "
      << c.layer_heights.back() << " m above the ground, " << c.range_min << " to " << c.range_max
      << " m away): is the pose right (metres, radians, z up)?";
    out.warn(WarningCause::input, s.str());
  }
}

Extractor::Extractor(ExtractorConfig config) : config_(std::move(config)) {
  validate(config_);
  impl_ = std::make_unique<Impl>(config_);
  // Every thread that describes layers gets its segmentation memory now, not in a frame.
  const int readings = impl_->binner.num_readings();
  impl_->pool.on_each_thread([&](int) { reserve_segmentation_scratch(config_, readings); });
}

Extractor::~Extractor() = default;
Extractor::Extractor(Extractor&&) noexcept = default;
Extractor& Extractor::operator=(Extractor&&) noexcept = default;

void Extractor::segment(const std::vector<float>& nearest, const std::vector<float>& robust,
                        double slicing_ms, Description& out) const {
  const auto t0 = Clock::now();
  const int layers = config_.num_layers();
  const int readings = impl_->binner.num_readings();
  out.layers.resize(static_cast<std::size_t>(layers));
  out.warnings.clear();
  out.warning_causes.clear();
  impl_->pool.parallel_for(layers, [&](int i) {
    const auto t_layer = Clock::now();
    Layer& layer = out.layers[static_cast<std::size_t>(i)];
    layer.z_min = config_.layer_heights[static_cast<std::size_t>(i)];
    layer.z_max = config_.layer_heights[static_cast<std::size_t>(i) + 1];
    const std::ptrdiff_t offset = static_cast<std::ptrdiff_t>(i) * readings;
    impl_->binner.make_scan(nearest.data() + offset, layer.scan);
    layer.nearest = layer.scan.ranges;
    if (!robust.empty()) impl_->binner.make_scan(robust.data() + offset, layer.scan);
    describe_layer(layer, config_);
    layer.time_ms = ms_since(t_layer);
  });
  const double segmentation_ms = ms_since(t0);
  out.timing_ms["virtual_laser"] = slicing_ms;
  out.timing_ms["segmentation"] = segmentation_ms;
  out.timing_ms["total"] = slicing_ms + segmentation_ms;
}

Description Extractor::process(const pcl::PointCloud<pcl::PointXYZ>& cloud) const {
  constexpr std::size_t kStride = sizeof(pcl::PointXYZ) / sizeof(float);
  if (!config_.passthrough && !cloud.empty())
    return process_points(&cloud[0].x, cloud.size(), kStride);
  // The design's reference path: a PassThrough filter per band.
  const auto t0 = Clock::now();
  const auto sliced = slice_with_passthrough(cloud, config_);
  Description out;
  segment(sliced.nearest, sliced.robust, ms_since(t0), out);
  impl_->cloud_warnings(config_, cloud.empty() ? nullptr : &cloud[0].x, cloud.size(), kStride, out);
  return out;
}

Description Extractor::process(const DepthImage& depth, const Intrinsics& intrinsics,
                               const Eigen::Matrix4d& T_base_camera) const {
  Description out;
  process(depth, intrinsics, T_base_camera, out);
  return out;
}

void Extractor::process(const DepthImage& depth, const Intrinsics& intrinsics,
                        const Eigen::Matrix4d& T_base_camera, Description& out) const {
  validate(depth);
  validate(intrinsics);
  validate_rigid(T_base_camera);
  check_units(depth);
  const auto t0 = Clock::now();
  const std::size_t size = static_cast<std::size_t>(config_.num_layers()) *
                           static_cast<std::size_t>(impl_->binner.num_readings());
  // Per calling thread (concurrent frames each have their own), their capacity kept.
  thread_local std::vector<float> ranges, robust;
  robust.clear();
  {
    // One frame at a time owns the cached per-pixel constants and the per-worker buffers.
    std::lock_guard<std::mutex> lock(impl_->projector_mutex);
    DepthProjector* projector =
        &impl_->projector_for(config_, intrinsics, T_base_camera, depth.width, depth.height);
    const int chunks = std::min(impl_->pool.size(), depth.height);
    auto& partial = impl_->partial;
    partial.resize(static_cast<std::size_t>(chunks));
    auto& packed = impl_->packed;
    packed.resize(static_cast<std::size_t>(chunks));
    const bool robust_scan = config_.robust_scan != 0;
    impl_->pool.parallel_for(chunks, [&](int c) {
      auto& work = partial[static_cast<std::size_t>(c)];
      work.resize(projector->work_size());
      projector->reset(work.data());
      const int begin = depth.height * c / chunks, end = depth.height * (c + 1) / chunks;
      projector->project(depth, begin, end, work.data(),
                         robust_scan ? &packed[static_cast<std::size_t>(c)] : nullptr);
    });
    ranges.assign(size, ScanBinner::empty());
    for (const auto& work : partial) projector->collect(work.data(), ranges.data());
    if (robust_scan) {
      // The robust nearest surface: the binned pixels again, against the window of each
      // reading's minimum (section III's minimum is heavy-tailed under depth noise).
      auto& limits = impl_->limits;
      limits.resize(projector->window_cells());
      projector->window_limits(ranges.data(), config_, limits.data());
      auto& sums = impl_->window_sums;
      sums.resize(static_cast<std::size_t>(chunks));
      impl_->pool.parallel_for(chunks, [&](int c) {
        auto& s = sums[static_cast<std::size_t>(c)];
        s.reset(projector->window_cells());
        accumulate_window(packed[static_cast<std::size_t>(c)], limits.data(), s);
      });
      robust.resize(size);
      const std::size_t far = projector->cells_per_lane();  // the pixels beyond range_max
      for (std::size_t i = 0; i < size; ++i) {
        std::int64_t inside = 0, outside = 0, count = 0, beyond = 0;
        for (const auto& s : sums) {
          inside += s.micrometres[i];
          outside += s.micrometres[i + far];
          count += s.count[i];
          beyond += s.count[i + far];
        }
        robust[i] = config_.robust_mean(1e-6 * static_cast<double>(inside), count,
                                        1e-6 * static_cast<double>(outside), beyond);
      }
    }
  }
  segment(ranges, robust, ms_since(t0), out);
  // Pose sanity, until each kind has been reported once: a sparse sample of the frame.
  if (!impl_->all_warned(kPose)) {
    const auto pose = pose_warnings(T_base_camera);
    if (!pose.empty() && impl_->first(kPose))
      for (const auto& w : pose) out.warn(WarningCause::input, w);
  }
  if (!impl_->all_warned(kFrameChecks)) {
    RangeCut* cut = impl_->range_cut(config_);
    const FrameCheck check = check_frame(depth, intrinsics, T_base_camera, kCheckStep, {}, cut);
    impl_->frame_warnings(config_, check, cut, out);
  }
}

Description Extractor::process_points(const Eigen::Ref<const PointsXYZf>& points) const {
  if (points.rows() > 0 && points.colStride() == 1)  // read in place, whatever the row stride
    return process_points(points.data(), static_cast<std::size_t>(points.rows()),
                          static_cast<std::size_t>(points.rowStride()));
  const PointsXYZf copy = points;
  return process_points(copy.data(), static_cast<std::size_t>(copy.rows()), 3);
}

Description Extractor::process_points(const Eigen::Ref<const PointsXYZd>& points) const {
  const PointsXYZf rounded = points.cast<float>();
  return process_points(rounded.data(), static_cast<std::size_t>(rounded.rows()), 3);
}

Description Extractor::process_points(const float* xyz, std::size_t n, std::size_t stride) const {
  Description out;
  process_points(xyz, n, stride, out);
  return out;
}

void Extractor::process_points(const float* xyz, std::size_t n, std::size_t stride,
                               Description& out) const {
  if (stride < 3) throw std::invalid_argument("points: stride must be at least 3 floats");
  if (config_.passthrough) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    cloud.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      cloud[i] = pcl::PointXYZ(xyz[i * stride], xyz[i * stride + 1], xyz[i * stride + 2]);
    cloud.is_dense = false;  // PassThrough then drops non-finite points
    out = process(cloud);
    return;
  }
  const auto t0 = Clock::now();
  thread_local SlicedRanges sliced;  // per calling thread, its capacity kept
  slice_fused(xyz, n, stride, config_, sliced);
  segment(sliced.nearest, sliced.robust, ms_since(t0), out);
  impl_->cloud_warnings(config_, xyz, n, stride, out);
}

Layer Extractor::process_scan(const Scan& scan) const {
  Layer layer;
  process_scan(scan, layer);
  return layer;
}

void Extractor::process_scan(const Scan& scan, Layer& out) const {
  const auto t0 = Clock::now();
  out.z_min = out.z_max = 0;
  out.scan = scan;
  out.nearest = scan.ranges;
  describe_layer(out, config_);
  out.time_ms = ms_since(t0);
}

}  // namespace layerscan
