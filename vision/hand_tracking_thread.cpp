#include "vision/hand_tracking_thread.h"

#include <deque>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "vision/hand_skeleton.h"

namespace mimi::vision {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

const char* to_string(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::starting:
      return "starting";
    case TrackingStatus::ok:
      return "ok";
    case TrackingStatus::lost:
      return "lost";
    case TrackingStatus::camera_failed:
      return "camera_failed";
    case TrackingStatus::ended:
      return "ended";
  }
  return "unknown";
}

cv::Mat make_preview(const cv::Mat& frame, const HandLandmarks* landmarks, int width, bool mirror) {
  if (frame.empty() || width <= 0) return {};
  const float scale = static_cast<float>(width) / frame.cols;
  const int height = std::max(1, cvRound(frame.rows * scale));
  cv::Mat preview;
  cv::resize(frame, preview, {width, height}, 0, 0,
             scale < 1.0f ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (landmarks) draw_hand_skeleton(preview, *landmarks, scale);
  if (mirror) cv::flip(preview, preview, 1);
  return preview;
}

HandTrackingThread::HandTrackingThread(HandTrackingOptions options)
    : options_(std::move(options)), tracker_(options_.tracker), normaliser_(options_.min_span) {}

HandTrackingThread::~HandTrackingThread() {
  stop();
}

void HandTrackingThread::start() {
  if (thread_.joinable()) return;
  stop_requested_ = false;
  running_ = true;
  tracker_.reset();
  capture_ = std::make_unique<CameraCapture>(options_.source);
  capture_->start();
  thread_ = std::thread([this] { run(); });
}

void HandTrackingThread::stop() {
  stop_requested_ = true;
  if (thread_.joinable()) thread_.join();
  if (capture_) capture_->stop();
  running_ = false;
}

HandSnapshot HandTrackingThread::snapshot() const {
  std::lock_guard lock(snapshot_mutex_);
  return snapshot_;
}

void HandTrackingThread::publish(HandSnapshot snapshot) {
  std::lock_guard lock(snapshot_mutex_);
  snapshot.sequence = snapshot_.sequence + 1;
  snapshot_ = std::move(snapshot);
}

void HandTrackingThread::begin_calibration() {
  std::lock_guard lock(normaliser_mutex_);
  normaliser_.begin_calibration();
}

bool HandTrackingThread::end_calibration() {
  std::lock_guard lock(normaliser_mutex_);
  return normaliser_.end_calibration();
}

bool HandTrackingThread::calibrating() const {
  std::lock_guard lock(normaliser_mutex_);
  return normaliser_.calibrating();
}

FingerRange HandTrackingThread::range() const {
  std::lock_guard lock(normaliser_mutex_);
  return normaliser_.range();
}

void HandTrackingThread::set_range(const FingerRange& range, bool fixed) {
  std::lock_guard lock(normaliser_mutex_);
  normaliser_.set_range(range, fixed);
}

nlohmann::json HandTrackingThread::save_normaliser() const {
  std::lock_guard lock(normaliser_mutex_);
  return normaliser_.save();
}

void HandTrackingThread::load_normaliser(const nlohmann::json& j) {
  std::lock_guard lock(normaliser_mutex_);
  normaliser_.load(j);
}

void HandTrackingThread::run() {
  HandSnapshot state;                    // what the next publication starts from
  std::deque<Clock::time_point> recent;  // publication times within the last second
  double latency_sum = 0.0;
  std::int64_t last_index = -1;
  try {
    while (!stop_requested_) {
      std::optional<CapturedFrame> frame =
          capture_->wait_newer(last_index, std::chrono::milliseconds(50));
      if (!frame) {
        const CaptureState cs = capture_->state();
        if (cs == CaptureState::failed || cs == CaptureState::ended) {
          state.status =
              cs == CaptureState::failed ? TrackingStatus::camera_failed : TrackingStatus::ended;
          state.message = capture_->message();
          state.hand = false;
          state.frames_dropped = capture_->frames_dropped();
          publish(state);
          break;
        }
        continue;
      }
      last_index = frame->index;
      const HandObservation obs = tracker_.process(frame->image);
      if (!options_.save_video_beside.empty()) {
        // On disk before any step can name it; a full file (or none yet) makes way for the next.
        std::lock_guard lock(video_mutex_);
        if (!video_ || !video_->write(frame->image)) {
          video_.reset();  // closes (and syncs) the full one first
          video_ = std::make_unique<CameraVideoWriter>(
              next_camera_video_path(options_.save_video_beside), frame->image.size(),
              capture_->source_fps() > 0 ? capture_->source_fps() : 30.0,
              options_.video_file_bytes);
          state.video_file = video_->path().filename().string();
          state.video_frame = -1;
          if (!video_->write(frame->image))
            throw std::runtime_error("a camera frame is larger than a whole video file");
        }
        ++state.video_frame;
      }

      state.hand = obs.hand;
      state.presence = obs.presence;
      state.inference_ms = obs.inference_ms;
      state.frame_index = frame->index;
      ++state.frames_tracked;
      state.palm_detections += obs.detected;
      if (obs.hand) {
        ++state.frames_with_hand;
        state.landmarks = obs.landmarks;
        state.distances = obs.distances;
        state.palm_score = obs.palm_score;
        std::lock_guard lock(normaliser_mutex_);
        state.command = normaliser_.update(obs.distances);
      }
      state.status = obs.hand ? TrackingStatus::ok : TrackingStatus::lost;
      state.message.clear();
      state.frames_dropped = capture_->frames_dropped();
      state.preview = make_preview(frame->image, obs.hand ? &obs.landmarks : nullptr,
                                   options_.preview_width, options_.mirror_preview);

      const auto now = Clock::now();
      state.latency_ms = std::chrono::duration<double, std::milli>(now - frame->captured).count();
      latency_sum += state.latency_ms;
      state.mean_latency_ms = latency_sum / state.frames_tracked;
      recent.push_back(now);
      while (now - recent.front() > std::chrono::seconds(1)) recent.pop_front();
      const double window = std::chrono::duration<double>(now - recent.front()).count();
      state.fps = recent.size() > 1 && window > 0 ? (recent.size() - 1) / window : 0.0;

      if (callback_) callback_(state);
      publish(state);
    }
  } catch (const std::exception& e) {
    state.status = TrackingStatus::camera_failed;
    state.message = std::string("hand tracking stopped: ") + e.what();
    publish(state);
  }
  {
    std::lock_guard lock(video_mutex_);
    video_.reset();  // indexed, synced and closed
  }
  running_ = false;
}

bool HandTrackingThread::sync_video() {
  std::lock_guard lock(video_mutex_);
  return !video_ || video_->sync();
}

}  // namespace mimi::vision
