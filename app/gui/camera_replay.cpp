#include "app/gui/camera_replay.h"

#include <spdlog/fmt/fmt.h>

#include "vision/hand_skeleton.h"

namespace mimi {
namespace {

// The landmarks of a reading with a hand (63 numbers: x, y, z of each point, in image pixels).
bool landmarks_of(const nlohmann::json& reading, vision::HandLandmarks& out) {
  const nlohmann::json& l = reading.value("landmarks", nlohmann::json());
  if (!reading.value("hand", false) || !l.is_array() || l.size() != 3 * out.size()) return false;
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      if (!l[3 * i + k].is_number()) return false;
      out[i][k] = l[3 * i + k].get<float>();
    }
  return true;
}

}  // namespace

CameraReplay::CameraReplay(const std::string& recording)
    : folder_(std::filesystem::path(recording).parent_path()) {}

ImTextureID CameraReplay::show(const nlohmann::json& reading) {
  const nlohmann::json file =
      reading.is_object() ? reading.value("video_file", nlohmann::json()) : nlohmann::json();
  const nlohmann::json frame =
      reading.is_object() ? reading.value("video_frame", nlohmann::json()) : nlohmann::json();
  if (!file.is_string() || !frame.is_number_integer() || frame.get<std::int64_t>() < 0) {
    why_ = "No camera frame was kept for this step.";
    return nullptr;
  }
  const std::string name = file.get<std::string>();
  const std::int64_t n = frame.get<std::int64_t>();
  if (name == shown_file_ && n == shown_frame_ && why_.empty()) return texture_.id();
  cv::Mat bgr;
  if (!read_frame(name, n, bgr)) {
    shown_frame_ = -1;
    return nullptr;
  }
  vision::HandLandmarks landmarks;
  if (landmarks_of(reading, landmarks)) vision::draw_hand_skeleton(bgr, landmarks);
  texture_.upload(bgr);
  shown_file_ = name;
  shown_frame_ = n;
  why_.clear();
  // The file's name after the recording's ("camera-1.avi"): the whole one seldom fits.
  const std::size_t camera = name.rfind(".camera-");
  caption_ =
      fmt::format("{}, frame {}", camera == std::string::npos ? name : name.substr(camera + 1), n);
  return texture_.id();
}

bool CameraReplay::read_frame(const std::string& file, std::int64_t frame, cv::Mat& bgr) {
  if (file != open_file_) {
    open_file_.clear();
    const std::filesystem::path path = folder_ / std::filesystem::path(file).filename();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      why_ = "The camera video " + path.string() + " is not there.";
      return false;
    }
    if (!video_.open(path.string())) {
      why_ = "The camera video " + path.string() + " cannot be read.";
      return false;
    }
    open_file_ = file;
    next_ = 0;
  }
  if (frame != next_) {
    video_.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(frame));
    next_ = frame;
  }
  if (!video_.read(bgr) || bgr.empty()) {
    why_ = fmt::format("The camera video {} has no frame {}.", file, frame);
    open_file_.clear();  // opened again for the next frame asked for
    return false;
  }
  ++next_;
  return true;
}

}  // namespace mimi
