// SPDX-License-Identifier: BSD-3-Clause
// Live capture: depth frames from an OpenNI2 device (a Kinect) or an .oni recording go straight
// into the Extractor on the grabber's own thread. OpenNI2 itself stays behind this header.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/depth_image.hpp"
#include "layerscan/description.hpp"
#include "layerscan/floor.hpp"

namespace layerscan {

/// Everything that goes wrong with a device or recording: no device, a missing, corrupt or
/// truncated file, a stream without field of view, a device lost mid-stream.
class GrabberError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The recording named as source does not exist.
class RecordingNotFound : public GrabberError {
 public:
  using GrabberError::GrabberError;
};

/// What happens when frames arrive faster than they are taken.
enum class QueuePolicy {
  Block,       ///< the capture thread waits: nothing is lost (recordings, analysis)
  DropOldest,  ///< the oldest waiting frame is dropped and counted (live robots want the newest)
};

struct GrabberOptions {
  /// "" = the first device; a device URI; or the path of an .oni file (any characters: OpenNI2
  /// gets a private short link to paths it cannot take)
  std::string source;
  bool realtime = false;       ///< recordings: play at the recorded rate, not as fast as possible
  bool repeat = false;         ///< recordings: start over after the last frame
  std::size_t queue_size = 8;  ///< frames waiting for the user, at most
  QueuePolicy policy = QueuePolicy::Block;
  std::optional<Intrinsics> intrinsics;  ///< default: from the stream's field of view
  Eigen::Matrix4d T_base_camera = Eigen::Matrix4d::Identity();  ///< optical -> base frame
  /// When set, every frame the grabber reads is written to this .oni (uncompressed, as read,
  /// so nothing captured is missing), complete once the grabber is closed. It is checked for
  /// being writable, and not the recording being played, when the grabber is made.
  std::string record_path;
  int width = 640, height = 480, fps = 30;  ///< depth mode asked of a live device
  double frame_timeout = 2.0;               ///< s without a frame before the device counts as lost
  /// > 0: the pose comes from the floor seen in the first floor_frames frames (estimate_floor
  /// over their pooled points; fewer when a recording is shorter) and T_base_camera is not
  /// used. Those frames are held back until then, so none is lost. No floor in view ends the
  /// capture with a GrabberError.
  int floor_frames = 0;
  FloorOptions floor_options;
};

/// One captured frame: the depth image it came from and its description.
struct GrabbedFrame {
  std::uint64_t sequence = 0;      ///< 0, 1, 2 ... in capture order; gaps are dropped frames
  std::uint64_t index = 0;         ///< the driver's frame number (recordings: 1..N)
  std::uint64_t timestamp_us = 0;  ///< the driver's timestamp (microseconds)
  int width = 0, height = 0;
  std::vector<std::uint16_t> depth;  ///< millimetres, row-major, 0 = no measurement
  Description description;
};

struct DeviceInfo {
  std::string uri, name, vendor;
};

class OpenNI2Grabber {
 public:
  /// Opens the source and reads its mode and field of view; throws GrabberError.
  OpenNI2Grabber(ExtractorConfig config, GrabberOptions options);
  ~OpenNI2Grabber();  ///< stops and joins the capture thread
  OpenNI2Grabber(const OpenNI2Grabber&) = delete;
  OpenNI2Grabber& operator=(const OpenNI2Grabber&) = delete;

  /// Starts streaming (and recording); a second call does nothing. After stop() it resumes
  /// where the stream was (a recording goes on in the same file); after close() it throws.
  void start();
  void stop();  ///< stops streaming; frames already queued can still be taken
  /// Stops and releases the device or recording (it can then be opened again); frames already
  /// queued can still be taken. The destructor closes too.
  void close();
  bool closed() const;

  /// The next frame, waiting up to timeout seconds; nullptr on timeout or when the stream has
  /// ended and every frame was taken (then finished() is true). Rethrows, once the queue is
  /// empty, the error that ended the capture thread.
  std::shared_ptr<GrabbedFrame> next(double timeout);

  bool finished() const;          ///< no frame will come any more and none is queued
  std::uint64_t dropped() const;  ///< frames dropped by QueuePolicy::DropOldest
  std::uint64_t delivered() const;
  bool is_file() const;
  int frame_count() const;  ///< frames in a recording; -1 for a live device
  int width() const;
  int height() const;
  double fps() const;
  const Intrinsics& intrinsics() const;
  /// The pose the frames are described with: options.T_base_camera, or once the first frames
  /// arrived with floor_frames > 0, the floor's.
  Eigen::Matrix4d T_base_camera() const;
  /// The floor estimate behind the pose when floor_frames > 0 and the first frames arrived.
  std::optional<FloorEstimate> floor() const;

  /// The OpenNI2 devices attached now (recordings, which OpenNI2 lists too, are left out).
  static std::vector<DeviceInfo> list_devices();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace layerscan
