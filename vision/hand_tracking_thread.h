// Webcam hand tracking in the background: a capture thread (CameraCapture, newest frame wins)
// and a tracking thread that runs the HandTracker on the newest frame, turns the fingertip
// distances into the 4-D command in [-1, 1] and publishes a snapshot under a lock. The app polls
// snapshot() for its dashboard and gets each new command through the callback (to feed a
// mimi::LatestCommandSource). When the hand is lost the command holds its last value.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <thread>

#include "vision/camera_capture.h"
#include "vision/camera_video_writer.h"
#include "vision/command_features.h"
#include "vision/hand_roi.h"
#include "vision/hand_tracker.h"

namespace mimi::vision {

enum class TrackingStatus {
  starting,       // no frame tracked yet
  ok,             // the newest frame has a hand
  lost,           // the newest frame has none; the command holds its last value
  camera_failed,  // the source could not be opened or stopped delivering (see message)
  ended,          // a video file ended (every frame delivered was tracked)
};
const char* to_string(TrackingStatus status);

struct HandSnapshot {
  TrackingStatus status = TrackingStatus::starting;
  std::string message;  // for camera_failed and ended; empty otherwise
  Eigen::Vector4f command = Eigen::Vector4f::Zero();    // normalised distances in [-1, 1]
  Eigen::Vector4f distances = Eigen::Vector4f::Zero();  // raw pixels, last frame with a hand
  bool hand = false;                                    // the newest frame has a hand
  HandLandmarks landmarks{};        // image pixels, of the last frame with a hand
  float presence = 0.0f;            // of the newest frame
  float palm_score = 0.0f;          // of the detection that started the current track
  double fps = 0.0;                 // frames tracked per second, over the last second
  double latency_ms = 0.0;          // newest frame: from its capture to its command's publication
  double mean_latency_ms = 0.0;     // the same, averaged over every frame tracked
  double inference_ms = 0.0;        // newest frame: time in the tracker
  std::int64_t frame_index = -1;    // the newest tracked frame's capture index
  std::int64_t frames_tracked = 0;  // frames the tracker ran on
  std::int64_t frames_with_hand = 0;
  std::int64_t palm_detections = 0;  // frames on which the palm detector ran
  std::int64_t frames_dropped = 0;   // captured frames replaced before the tracker took them
  std::int64_t video_frame = -1;     // the newest frame's number in the saved video; -1: not saved
  std::string video_file;            // that video's file name (no folder); empty: not saved
  cv::Mat preview;             // small BGR image with the skeleton drawn; empty before a frame
  std::uint64_t sequence = 0;  // increases with each publication
};

struct HandTrackingOptions {
  CaptureSource source = CaptureSource::camera(0);
  HandTrackerOptions tracker;
  float min_span = 40.0f;      // FingerRangeNormaliser's narrowest range, pixels
  int preview_width = 320;     // 0: no preview
  bool mirror_preview = true;  // a selfie view, as a participant expects
  // Non-empty (a recording's path): every tracked frame is also written, in order and before its
  // snapshot is published, to RECORDING.camera-N.avi (CameraVideoWriter), N the first free
  // number, and on in the next such file when one is full; the snapshot's video_file and
  // video_frame say where. For studies that keep the raw camera images.
  std::string save_video_beside;
  std::uint64_t video_file_bytes = CameraVideoWriter::kMaxFileBytes;  // a file's most
};

class HandTrackingThread {
 public:
  // Called on the tracking thread after each tracked frame with the snapshot about to be
  // published (its command holds while the hand is lost). Keep it short.
  using SnapshotCallback = std::function<void(const HandSnapshot& snapshot)>;

  // Loads the models here, on the caller's thread (throws ModelFilesError when they are
  // missing or damaged); nothing runs until start().
  explicit HandTrackingThread(HandTrackingOptions options);
  ~HandTrackingThread();  // stop()
  HandTrackingThread(const HandTrackingThread&) = delete;
  HandTrackingThread& operator=(const HandTrackingThread&) = delete;

  // Set before start().
  void set_snapshot_callback(SnapshotCallback callback) { callback_ = std::move(callback); }

  void start();
  // Stops both threads and joins them (the last snapshot stays readable).
  void stop();
  bool running() const { return running_; }

  // A copy of the newest snapshot (the preview image is shared, never written again).
  HandSnapshot snapshot() const;

  // Makes every kept frame published so far survive a power cut (CameraVideoWriter::sync);
  // true when no video is kept or open. The runner calls it before it commits an episode whose
  // steps name these frames. It holds the tracking thread for the length of one sync.
  bool sync_video();

  // The normaliser, under a lock (the tracking thread feeds it).
  void begin_calibration();
  bool end_calibration();
  bool calibrating() const;
  FingerRange range() const;
  void set_range(const FingerRange& range, bool fixed = true);
  nlohmann::json save_normaliser() const;
  void load_normaliser(const nlohmann::json& j);

 private:
  void run();
  void publish(HandSnapshot snapshot);

  HandTrackingOptions options_;
  HandTracker tracker_;
  std::unique_ptr<CameraCapture> capture_;
  SnapshotCallback callback_;
  std::thread thread_;
  std::atomic<bool> stop_requested_{false}, running_{false};

  mutable std::mutex normaliser_mutex_;
  FingerRangeNormaliser normaliser_;

  mutable std::mutex snapshot_mutex_;
  HandSnapshot snapshot_;

  std::mutex video_mutex_;
  std::unique_ptr<CameraVideoWriter> video_;  // the open kept-frames file, once a frame came
};

// The preview: frame scaled to width (keeping its aspect), the skeleton drawn when hand, then
// mirrored if asked.
cv::Mat make_preview(const cv::Mat& frame, const HandLandmarks* landmarks, int width, bool mirror);

}  // namespace mimi::vision
