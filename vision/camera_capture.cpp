#include "vision/camera_capture.h"

namespace mimi::vision {

namespace {
using Clock = std::chrono::steady_clock;

// A camera that returns no frame for this long is taken as disconnected.
constexpr auto kCameraSilence = std::chrono::seconds(2);
}  // namespace

CaptureSource CaptureSource::camera(int index) {
  CaptureSource s;
  s.kind = Kind::camera;
  s.camera_index = index;
  return s;
}

CaptureSource CaptureSource::video_file(const std::filesystem::path& path, bool paced) {
  CaptureSource s;
  s.kind = Kind::file;
  s.file = path;
  s.paced = paced;
  return s;
}

std::string CaptureSource::describe() const {
  return kind == Kind::camera ? "camera " + std::to_string(camera_index)
                              : "video file " + file.string();
}

bool open_video_file(cv::VideoCapture& capture, const std::filesystem::path& path) {
  return capture.open(path.string(), cv::CAP_FFMPEG) ||
         capture.open(path.string(), cv::CAP_OPENCV_MJPEG);
}

bool video_file_has_a_frame(const std::filesystem::path& path) {
  cv::VideoCapture capture;
  cv::Mat image;
  return open_video_file(capture, path) && capture.read(image) && !image.empty() &&
         image.type() == CV_8UC3;
}

const char* to_string(CaptureState state) {
  switch (state) {
    case CaptureState::opening:
      return "opening";
    case CaptureState::running:
      return "running";
    case CaptureState::ended:
      return "ended";
    case CaptureState::failed:
      return "failed";
    case CaptureState::stopped:
      return "stopped";
  }
  return "unknown";
}

CameraCapture::CameraCapture(CaptureSource source) : source_(std::move(source)) {}

CameraCapture::~CameraCapture() {
  stop();
}

void CameraCapture::start() {
  if (thread_.joinable() || finished()) return;
  thread_ = std::thread([this] { run(); });
}

void CameraCapture::stop() {
  stop_requested_ = true;
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  if (state_ == CaptureState::opening || state_ == CaptureState::running) {
    state_ = CaptureState::stopped;
    message_ = "stopped";
  }
  changed_.notify_all();
}

CaptureState CameraCapture::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

std::string CameraCapture::message() const {
  std::lock_guard lock(mutex_);
  return message_;
}

bool CameraCapture::finished() const {
  const CaptureState s = state();
  return s == CaptureState::ended || s == CaptureState::failed || s == CaptureState::stopped;
}

std::optional<CapturedFrame> CameraCapture::wait_newer(std::int64_t after,
                                                       std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] {
    return latest_.index > after ||
           (state_ != CaptureState::opening && state_ != CaptureState::running);
  });
  if (latest_.index <= after) return std::nullopt;
  latest_taken_ = std::max(latest_taken_, latest_.index);
  return latest_;
}

void CameraCapture::finish(CaptureState state, const std::string& message) {
  std::lock_guard lock(mutex_);
  state_ = state;
  message_ = message;
  changed_.notify_all();
}

void CameraCapture::publish(CapturedFrame frame) {
  std::lock_guard lock(mutex_);
  if (latest_.index >= 0 && latest_taken_ < latest_.index) ++frames_dropped_;
  latest_ = std::move(frame);
  ++frames_read_;
  changed_.notify_all();
}

void CameraCapture::run() {
  const std::string name = source_.describe();
  try {
    cv::VideoCapture capture;
    if (source_.kind == CaptureSource::Kind::camera) {
      const std::filesystem::path device = "/dev/video" + std::to_string(source_.camera_index);
      std::error_code ec;
      if (source_.camera_index < 0 || !std::filesystem::exists(device, ec))
        return finish(CaptureState::failed,
                      name + ": no " + device.string() + " (is a webcam connected?)");
      if (!capture.open(source_.camera_index, cv::CAP_V4L2))
        return finish(CaptureState::failed,
                      name + ": cannot open " + device.string() + " (in use by another program?)");
      // Over USB 2 a webcam's raw YUYV above 640x480 runs at 5-10 FPS (1280x720 at 30 FPS is 55
      // MB/s); most give 30 FPS there only as motion JPEG. So ask for it; without, the default.
      if (source_.width * source_.height > 640 * 480)
        capture.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'));
      capture.set(cv::CAP_PROP_FRAME_WIDTH, source_.width);
      capture.set(cv::CAP_PROP_FRAME_HEIGHT, source_.height);
      capture.set(cv::CAP_PROP_FPS, source_.fps);
    } else {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(source_.file, ec))
        return finish(CaptureState::failed, name + ": no such file");
      if (!open_video_file(capture, source_.file))
        return finish(CaptureState::failed, name + ": cannot read a video from it");
    }
    double fps = capture.get(cv::CAP_PROP_FPS);
    if (!(fps > 0.0 && fps < 1000.0)) fps = source_.fps;
    source_fps_ = fps;
    {
      std::lock_guard lock(mutex_);
      if (state_ == CaptureState::opening) state_ = CaptureState::running;
    }
    const auto start = Clock::now();
    auto last_frame = start;
    std::int64_t index = 0;
    while (!stop_requested_) {
      cv::Mat image;
      const bool ok = capture.read(image) && !image.empty();
      if (!ok) {
        if (source_.kind == CaptureSource::Kind::file)
          return finish(CaptureState::ended,
                        name + ": ended after " + std::to_string(index) + " frames");
        if (Clock::now() - last_frame > kCameraSilence)
          return finish(CaptureState::failed, name + ": stopped delivering frames (disconnected?)");
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      if (image.type() != CV_8UC3)
        return finish(CaptureState::failed, name + ": frames are not 8-bit colour images");
      CapturedFrame frame;
      frame.index = index;
      if (source_.kind == CaptureSource::Kind::file) {
        frame.media_time = index / fps;
        if (source_.paced) {
          const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(frame.media_time));
          while (!stop_requested_ && Clock::now() < due)
            std::this_thread::sleep_for(
                std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(20)));
        }
      }
      frame.captured = last_frame = Clock::now();
      if (source_.kind == CaptureSource::Kind::camera)
        frame.media_time = std::chrono::duration<double>(frame.captured - start).count();
      frame.image = std::move(image);
      publish(std::move(frame));
      ++index;
    }
  } catch (const std::exception& e) {
    finish(CaptureState::failed, name + ": " + e.what());
  } catch (...) {
    finish(CaptureState::failed, name + ": unknown error");
  }
}

}  // namespace mimi::vision
