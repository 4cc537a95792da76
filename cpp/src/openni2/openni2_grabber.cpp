// SPDX-License-Identifier: BSD-3-Clause
// The capture path, on OpenNI2's own Device / VideoStream / VideoFrameRef: the same code serves
// a Kinect and an .oni recording (played by OpenNI2's OniFile driver). Pitfalls measured on
// OpenNI2 2.2 are in docs/openni2.md; each workaround below cites them.
#include "layerscan/openni2_grabber.hpp"

#include <OpenNI.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <mutex>
#include <set>
#include <thread>
#include <utility>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include "capture_threads.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/oni_writer.hpp"

namespace layerscan {

namespace {

std::string openni_error() {
  const char* e = openni::OpenNI::getExtendedError();
  return (e && *e) ? e : "no details";
}

void ensure_openni() {
  static std::once_flag once;
  static openni::Status status = openni::STATUS_ERROR;
  std::call_once(once, [] { status = openni::OpenNI::initialize(); });
  if (status != openni::STATUS_OK)
    throw GrabberError("OpenNI2 failed to initialise: " + openni_error());
}

bool looks_like_file(const std::string& source) {
  if (source.empty()) return false;
  std::string lower = source;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  return (lower.size() > 4 && lower.compare(lower.size() - 4, 4, ".oni") == 0) ||
         std::filesystem::is_regular_file(source);
}

/// True when OpenNI2 can take path as it is: printable ASCII and under 255 characters (it
/// crashed on a non-ASCII path and fails on 256+ characters, docs/openni2.md).
bool openni_safe(const std::string& path) {
  if (path.size() >= 200) return false;
  return std::all_of(path.begin(), path.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
}

/// A private folder with short ASCII names, for paths OpenNI2 cannot take: a link to the
/// recording to play.
class PrivateFolder {
 public:
  PrivateFolder() = default;
  PrivateFolder(const PrivateFolder&) = delete;
  PrivateFolder& operator=(const PrivateFolder&) = delete;
  ~PrivateFolder() { remove(); }
  const std::string& path() {
    if (path_.empty()) {
      std::string pattern = (std::filesystem::temp_directory_path() / "layerscan-XXXXXX").string();
      if (!mkdtemp(pattern.data()) || !openni_safe(pattern))
        throw GrabberError("cannot create a private folder for OpenNI2's paths in " +
                           std::filesystem::temp_directory_path().string());
      path_ = pattern;
    }
    return path_;
  }
  void remove() {
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    path_.clear();
  }

 private:
  std::string path_;
};

/// Throws GrabberError unless a file can be written at path. A file that is not there yet is
/// created and removed again (permission bits alone say little to root).
void require_writable(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::is_directory(p, ec))
    throw GrabberError("cannot record to '" + path + "': it is a folder");
  if (!fs::is_directory(dir, ec))
    throw GrabberError("cannot record to '" + path + "': no such folder '" + dir.string() + "'");
  const bool exists = fs::exists(p, ec);
  const int fd =
      ::open(path.c_str(), exists ? O_WRONLY | O_APPEND : O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) throw GrabberError("cannot record to '" + path + "': " + std::strerror(errno));
  ::close(fd);
  if (!exists) fs::remove(p, ec);
}

/// Recordings open in this process: opening one path twice at once crashes OpenNI2 at close.
std::mutex open_files_mutex;
std::set<std::string> open_files;

}  // namespace

struct OpenNI2Grabber::Impl {
  Impl(ExtractorConfig c, GrabberOptions o) : options(std::move(o)), extractor(std::move(c)) {}

  GrabberOptions options;
  Extractor extractor;
  openni::Device device;
  openni::VideoStream stream;
  std::unique_ptr<OniWriter> writer;  ///< the recording, frame by frame as captured
  std::string registered_path;
  bool file = false, stream_created = false, started = false, closed = false;
  std::uint64_t captured = 0;  ///< frames read from the source so far (resumes count on)
  std::vector<std::shared_ptr<GrabbedFrame>> pending;  ///< held back for the floor estimate
  bool floor_known = false;
  PrivateFolder private_folder;
  int frames = -1, width = 0, height = 0;
  double fps = 0;
  Intrinsics intrinsics;

  std::future<void> worker;  ///< the capture loop, on one of the CaptureThreads
  std::atomic<bool> stop_requested{false};
  mutable std::mutex mutex;
  std::condition_variable has_frame, has_room;
  std::deque<std::shared_ptr<GrabbedFrame>> queue;
  bool ended = false;
  std::exception_ptr error;
  std::atomic<std::uint64_t> dropped{0}, delivered{0};
  std::optional<FloorEstimate> floor;  ///< guarded by mutex, like options.T_base_camera's writes

  void open();
  void check_options() const;
  void open_device();
  void configure_stream();
  void read_mode();
  void run();
  void push(std::shared_ptr<GrabbedFrame> frame);
  void describe(GrabbedFrame& frame);
  void calibrate(const std::vector<std::shared_ptr<GrabbedFrame>>& frames);
  void close();
};

void OpenNI2Grabber::Impl::open() {
  check_options();
  ensure_openni();
  open_device();
  if (!device.hasSensor(openni::SENSOR_DEPTH) ||
      stream.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK)
    throw GrabberError("the source has no depth stream: " + openni_error());
  stream_created = true;
  configure_stream();
  read_mode();
}

void OpenNI2Grabber::Impl::check_options() const {
  validate_rigid(options.T_base_camera);
  if (options.floor_frames < 0) throw std::invalid_argument("floor_frames: must be >= 0");
  if (options.floor_frames > 0) validate(options.floor_options);
  if (options.queue_size == 0) throw std::invalid_argument("queue_size: must be at least 1");
  if (!(options.frame_timeout > 0)) throw std::invalid_argument("frame_timeout: must be positive");
  if (options.intrinsics) validate(*options.intrinsics);
  if (!options.record_path.empty()) {
    require_writable(options.record_path);
    namespace fs = std::filesystem;
    std::error_code ec;
    if (looks_like_file(options.source) && fs::exists(options.source, ec) &&
        fs::weakly_canonical(options.record_path, ec) == fs::weakly_canonical(options.source, ec))
      throw GrabberError("cannot record to '" + options.record_path +
                         "': it is the recording "
                         "being played, which recording over it would destroy");
  }
}

void OpenNI2Grabber::Impl::open_device() {
  const std::string& src = options.source;
  file = looks_like_file(src);
  if (file) {
    if (!std::filesystem::is_regular_file(src))
      throw RecordingNotFound("no such recording: '" + src + "'");
    const std::string key = std::filesystem::canonical(src).string();
    {
      std::lock_guard<std::mutex> lock(open_files_mutex);
      if (!open_files.insert(key).second)
        throw GrabberError("recording '" + src +
                           "' is already open in this process; OpenNI2 "
                           "cannot play one file twice at once");
    }
    registered_path = key;
    std::string openable = src;
    if (!openni_safe(src)) {  // OpenNI2 gets a short ASCII link to it
      openable = private_folder.path() + "/source.oni";
      std::filesystem::create_symlink(key, openable);
    }
    if (device.open(openable.c_str()) != openni::STATUS_OK)
      throw GrabberError("cannot open recording '" + src + "': not a playable .oni file (" +
                         openni_error() + ")");
  } else if (src.empty()) {
    // Not openni::ANY_DEVICE: OpenNI2 lists every recording it has played as a device too.
    const auto devices = OpenNI2Grabber::list_devices();
    if (devices.empty())
      throw GrabberError("no OpenNI2 device is attached (is a Kinect plugged in?)");
    if (device.open(devices.front().uri.c_str()) != openni::STATUS_OK)
      throw GrabberError("cannot open OpenNI2 device '" + devices.front().uri +
                         "': " + openni_error());
  } else if (device.open(src.c_str()) != openni::STATUS_OK) {
    throw GrabberError("cannot open OpenNI2 device '" + src + "': " + openni_error());
  }
}

void OpenNI2Grabber::Impl::configure_stream() {
  if (file) {
    openni::PlaybackControl* playback = device.getPlaybackControl();
    // Repeat stays on in OpenNI2 (off, its player spins a core after the last frame); the
    // grabber itself stops after frame_count() frames unless the user asked for repeat.
    playback->setRepeatEnabled(true);
    // Manual speed (-1): a frame is produced per waitForAnyStream, every frame exactly once.
    playback->setSpeed(options.realtime ? 1.0f : -1.0f);
    frames = playback->getNumberOfFrames(stream);
    if (frames <= 0) throw GrabberError("recording '" + options.source + "' holds no depth frames");
  } else {
    // setVideoMode fails on file devices; on a live device ask for the requested mode.
    const auto& modes = stream.getSensorInfo().getSupportedVideoModes();
    bool found = false;
    for (int i = 0; i < modes.getSize() && !found; ++i) {
      const auto& m = modes[i];
      if (m.getResolutionX() == options.width && m.getResolutionY() == options.height &&
          m.getFps() == options.fps && m.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_1_MM)
        found = stream.setVideoMode(m) == openni::STATUS_OK;
    }
    if (!found)
      throw GrabberError("the device offers no " + std::to_string(options.width) + "x" +
                         std::to_string(options.height) + " @ " + std::to_string(options.fps) +
                         " Hz DEPTH_1_MM mode");
    stream.setMirroringEnabled(false);
  }
}

/// Mode and field of view, read once, before start().
void OpenNI2Grabber::Impl::read_mode() {
  const openni::VideoMode mode = stream.getVideoMode();
  if (mode.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_1_MM)
    throw GrabberError("the depth stream is not in millimetres (pixel format " +
                       std::to_string(static_cast<int>(mode.getPixelFormat())) + ")");
  width = mode.getResolutionX();
  height = mode.getResolutionY();
  fps = mode.getFps();
  if (width <= 0 || height <= 0) throw GrabberError("the depth stream reports no resolution");
  if (options.intrinsics) {
    intrinsics = *options.intrinsics;
  } else {
    const double hfov = stream.getHorizontalFieldOfView();
    const double vfov = stream.getVerticalFieldOfView();
    if (!(std::isfinite(hfov) && hfov > 0 && hfov < M_PI && std::isfinite(vfov) && vfov > 0 &&
          vfov < M_PI))
      throw GrabberError("the depth stream reports no field of view; give the intrinsics");
    // f from the field of view, centre at ((W-1)/2, (H-1)/2) as PCL's OpenNI2 grabber does.
    intrinsics = {width / (2 * std::tan(hfov / 2)), height / (2 * std::tan(vfov / 2)),
                  (width - 1) / 2.0, (height - 1) / 2.0};
  }
}

void OpenNI2Grabber::Impl::push(std::shared_ptr<GrabbedFrame> frame) {
  std::unique_lock<std::mutex> lock(mutex);
  if (options.policy == QueuePolicy::Block) {
    // Stopping while the queue is full keeps the frame (one over queue_size): it was read from
    // the source, and a resumed grabber delivers it first.
    has_room.wait(lock, [&] { return queue.size() < options.queue_size || stop_requested; });
  } else if (queue.size() >= options.queue_size) {
    queue.pop_front();
    ++dropped;
  }
  queue.push_back(std::move(frame));
  has_frame.notify_one();
}

void OpenNI2Grabber::Impl::describe(GrabbedFrame& f) {
  f.description = extractor.process(DepthImage::uint16(f.depth.data(), f.width, f.height),
                                    intrinsics, options.T_base_camera);
}

void OpenNI2Grabber::Impl::calibrate(const std::vector<std::shared_ptr<GrabbedFrame>>& frames) {
  std::vector<DepthImage> images;
  for (const auto& f : frames)
    images.push_back(DepthImage::uint16(f->depth.data(), f->width, f->height));
  try {
    const FloorEstimate e = estimate_floor(images, intrinsics, options.floor_options);
    std::lock_guard<std::mutex> lock(mutex);
    floor = e;
    options.T_base_camera = e.T_base_camera;
  } catch (const std::invalid_argument& e) {
    throw GrabberError("the pose from the floor of the first " + std::to_string(frames.size()) +
                       " frames: " + e.what());
  }
}

void OpenNI2Grabber::Impl::run() {
  try {
    const std::uint64_t limit =
        (file && !options.repeat) ? static_cast<std::uint64_t>(frames) : UINT64_MAX;
    const std::size_t calibration = static_cast<std::size_t>(
        std::min<std::uint64_t>(static_cast<std::uint64_t>(options.floor_frames), limit));
    for (std::uint64_t& n = captured; n < limit && !stop_requested; ++n) {
      openni::VideoStream* streams[] = {&stream};
      int ready = -1;
      double waited = 0;
      bool got = false;
      while (!stop_requested && !got) {
        got = openni::OpenNI::waitForAnyStream(streams, 1, &ready, 100) == openni::STATUS_OK;
        if (got) break;
        waited += 0.1;
        if (waited >= options.frame_timeout)
          throw GrabberError(file ? "the recording stopped after " + std::to_string(n) + " of " +
                                        std::to_string(frames) + " frames: truncated or corrupt"
                                  : "no depth frame for " + std::to_string(options.frame_timeout) +
                                        " s: the device was unplugged or stopped");
      }
      if (!got) break;
      openni::VideoFrameRef ref;
      if (stream.readFrame(&ref) != openni::STATUS_OK || !ref.isValid())
        throw GrabberError("reading a depth frame failed: " + openni_error());
      if (ref.getWidth() != width || ref.getHeight() != height)
        throw GrabberError("a depth frame changed size mid-stream");
      auto frame = std::make_shared<GrabbedFrame>();
      frame->sequence = n;
      frame->index = static_cast<std::uint64_t>(ref.getFrameIndex());
      frame->timestamp_us = ref.getTimestamp();
      frame->width = width;
      frame->height = height;
      frame->depth.resize(static_cast<std::size_t>(width) * height);
      const auto* src = static_cast<const unsigned char*>(ref.getData());
      for (int v = 0; v < height; ++v)
        std::memcpy(frame->depth.data() + static_cast<std::size_t>(v) * width,
                    src + static_cast<std::size_t>(v) * ref.getStrideInBytes(),
                    static_cast<std::size_t>(width) * sizeof(std::uint16_t));
      if (writer) {  // timestamps must increase, also when a repeating recording starts over
        const auto last = writer->last_timestamp();
        const auto ts = static_cast<std::int64_t>(frame->timestamp_us);
        writer->add(frame->depth.data(), ts > last ? ts : last + 1);
      }
      if (calibration > 0 && !floor_known) {  // held back until the floor gives the pose
        pending.push_back(std::move(frame));
        if (pending.size() < calibration) continue;
        calibrate(pending);
        floor_known = true;
        for (auto& f : pending) {
          describe(*f);
          push(std::move(f));
        }
        pending.clear();
        continue;
      }
      describe(*frame);
      push(std::move(frame));
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex);
    error = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ended = true;
  has_frame.notify_all();
}

void OpenNI2Grabber::Impl::close() {
  if (stream_created) {
    stream.destroy();
    stream_created = false;
  }
  if (device.isValid()) device.close();
  private_folder.remove();
  if (!registered_path.empty()) {
    std::lock_guard<std::mutex> lock(open_files_mutex);
    open_files.erase(registered_path);
    registered_path.clear();
  }
}

OpenNI2Grabber::OpenNI2Grabber(ExtractorConfig config, GrabberOptions options)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(options))) {
  try {
    impl_->open();
  } catch (...) {
    impl_->close();
    throw;
  }
}

OpenNI2Grabber::~OpenNI2Grabber() {
  close();
}

void OpenNI2Grabber::close() {
  stop();
  if (impl_->writer) {
    impl_->writer->close();  // the recording's trailer: playable from here on
    impl_->writer.reset();
  }
  impl_->close();
  impl_->closed = true;
}

bool OpenNI2Grabber::closed() const {
  return impl_->closed;
}

void OpenNI2Grabber::start() {
  Impl& d = *impl_;
  if (d.started) return;
  if (d.closed) throw GrabberError("the grabber is closed: create a new one to capture again");
  if (!d.options.record_path.empty() && !d.writer) {
    // Our own writer, not OpenNI2's Recorder: it writes each frame as the capture loop reads
    // it, so nothing captured is missing from the file (the Recorder's own thread lost the
    // last frame on a loaded machine), and it takes any path.
    const Intrinsics& k = d.intrinsics;
    try {
      d.writer = std::make_unique<OniWriter>(d.options.record_path, d.width, d.height,
                                             std::max(1, static_cast<int>(std::lround(d.fps))),
                                             2 * std::atan(d.width / (2 * k.fx)),
                                             2 * std::atan(d.height / (2 * k.fy)));
    } catch (const std::exception& e) {
      throw GrabberError(std::string("cannot record: ") + e.what());
    }
  }
  if (d.stream.start() != openni::STATUS_OK)
    throw GrabberError("the depth stream did not start: " + openni_error());
  d.started = true;
  d.stop_requested = false;
  {
    std::lock_guard<std::mutex> lock(d.mutex);
    d.ended = false;
  }
  d.worker = detail::CaptureThreads::instance().run([&d] { d.run(); });
}

void OpenNI2Grabber::stop() {
  Impl& d = *impl_;
  if (!d.started) return;
  d.stop_requested = true;
  d.has_room.notify_all();
  if (d.worker.valid()) d.worker.wait();
  d.stream.stop();
  d.started = false;
  std::lock_guard<std::mutex> lock(d.mutex);
  d.ended = true;
  d.has_frame.notify_all();
}

std::shared_ptr<GrabbedFrame> OpenNI2Grabber::next(double timeout) {
  Impl& d = *impl_;
  std::unique_lock<std::mutex> lock(d.mutex);
  d.has_frame.wait_for(lock, std::chrono::duration<double>(std::max(timeout, 0.0)),
                       [&] { return !d.queue.empty() || d.ended || !d.started; });
  if (!d.queue.empty()) {
    auto frame = std::move(d.queue.front());
    d.queue.pop_front();
    ++d.delivered;
    d.has_room.notify_one();
    return frame;
  }
  if (d.error) std::rethrow_exception(std::exchange(d.error, nullptr));
  return nullptr;
}

bool OpenNI2Grabber::finished() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->ended && impl_->queue.empty() && !impl_->error;
}

std::uint64_t OpenNI2Grabber::dropped() const {
  return impl_->dropped;
}
std::uint64_t OpenNI2Grabber::delivered() const {
  return impl_->delivered;
}
bool OpenNI2Grabber::is_file() const {
  return impl_->file;
}
int OpenNI2Grabber::frame_count() const {
  return impl_->frames;
}
int OpenNI2Grabber::width() const {
  return impl_->width;
}
int OpenNI2Grabber::height() const {
  return impl_->height;
}
double OpenNI2Grabber::fps() const {
  return impl_->fps;
}
const Intrinsics& OpenNI2Grabber::intrinsics() const {
  return impl_->intrinsics;
}
Eigen::Matrix4d OpenNI2Grabber::T_base_camera() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->options.T_base_camera;
}

std::optional<FloorEstimate> OpenNI2Grabber::floor() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->floor;
}

std::vector<DeviceInfo> OpenNI2Grabber::list_devices() {
  ensure_openni();
  openni::Array<openni::DeviceInfo> devices;
  openni::OpenNI::enumerateDevices(&devices);
  std::vector<DeviceInfo> out;
  for (int i = 0; i < devices.getSize(); ++i)
    if (!looks_like_file(devices[i].getUri()))  // recordings played before are listed too
      out.push_back({devices[i].getUri(), devices[i].getName(), devices[i].getVendor()});
  return out;
}

}  // namespace layerscan
