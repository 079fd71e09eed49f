// Frames from a webcam or a video file, read on their own thread. Only the newest frame is kept:
// a frame nobody took before the next one arrived is dropped, never queued, so a slow consumer
// always gets the present. Failures (no camera, a camera that stops delivering, an unreadable
// file) end the thread with state failed and a message; nothing is thrown out of it.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <thread>

namespace mimi::vision {

struct CaptureSource {
  enum class Kind { camera, file };
  Kind kind = Kind::camera;
  int camera_index = 0;
  std::filesystem::path file;
  bool paced = true;  // files: deliver frames at the file's frame rate; false: as fast as read
  // Asked of a camera (it may give something else).
  int width = 640, height = 480;
  double fps = 30.0;

  static CaptureSource camera(int index);
  static CaptureSource video_file(const std::filesystem::path& path, bool paced = true);
  std::string describe() const;  // "camera 0", "video file clip.avi"
};

struct CapturedFrame {
  cv::Mat image;                                   // BGR, 8-bit; nobody writes to it afterwards
  std::int64_t index = -1;                         // 0, 1, ... in reading order
  double media_time = 0.0;                         // seconds: a file's position, else since start
  std::chrono::steady_clock::time_point captured;  // when it was read
};

// Opens a video file with FFmpeg, else OpenCV's own motion-JPEG reader (GStreamer is never
// tried: it prints warnings for files it cannot play). False if neither reads it.
bool open_video_file(cv::VideoCapture& capture, const std::filesystem::path& path);
// True when OpenCV reads at least one colour frame from the file (a text file opens as nothing).
bool video_file_has_a_frame(const std::filesystem::path& path);

enum class CaptureState { opening, running, ended, failed, stopped };
const char* to_string(CaptureState state);

class CameraCapture {
 public:
  explicit CameraCapture(CaptureSource source);
  ~CameraCapture();
  CameraCapture(const CameraCapture&) = delete;
  CameraCapture& operator=(const CameraCapture&) = delete;

  // Starts the capture thread, which opens the source (once; a second call does nothing).
  void start();
  // Asks the thread to stop and joins it; state() becomes stopped unless it ended or failed.
  void stop();

  // The newest frame with an index above after, waiting up to timeout for one; nullopt when none
  // came in time or the source is finished (see state()). A frame is never handed out twice to
  // the same `after`, and one left when the source ends is still handed out.
  std::optional<CapturedFrame> wait_newer(std::int64_t after, std::chrono::milliseconds timeout);

  CaptureState state() const;
  std::string message() const;  // why it failed or ended; empty while running
  bool finished() const;        // ended, failed or stopped
  std::int64_t frames_read() const { return frames_read_; }
  std::int64_t frames_dropped() const { return frames_dropped_; }  // replaced before taken
  double source_fps() const { return source_fps_; }                // 0 until opened
  const CaptureSource& source() const { return source_; }

 private:
  void run();
  void finish(CaptureState state, const std::string& message);
  void publish(CapturedFrame frame);

  CaptureSource source_;
  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<std::int64_t> frames_read_{0}, frames_dropped_{0};
  std::atomic<double> source_fps_{0.0};

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  CaptureState state_ = CaptureState::opening;
  std::string message_;
  CapturedFrame latest_;
  std::int64_t latest_taken_ = -1;  // the newest index handed out
};

}  // namespace mimi::vision
