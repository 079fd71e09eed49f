#include "app/camera_frames.h"

#include <spdlog/fmt/fmt.h>

#include "vision/hand_skeleton.h"

namespace mimi {
namespace {

// The landmarks of a reading with a hand (63 numbers: x, y, z of each point, in image pixels).
bool landmarks_of(const nlohmann::json& reading, vision::HandLandmarks& out) {
  const nlohmann::json l = reading.value("landmarks", nlohmann::json());
  if (!reading.value("hand", false) || !l.is_array() || l.size() != 3 * out.size()) return false;
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) {
      if (!l[3 * i + k].is_number()) return false;
      out[i][static_cast<int>(k)] = l[3 * i + k].get<float>();
    }
  return true;
}

}  // namespace

CameraFrames::CameraFrames(const std::string& recording)
    : folder_(std::filesystem::path(recording).parent_path()) {}

bool CameraFrames::frame_of(const nlohmann::json& reading, std::string& file, std::int64_t& frame) {
  if (!reading.is_object()) return false;
  const nlohmann::json f = reading.value("video_file", nlohmann::json());
  const nlohmann::json n = reading.value("video_frame", nlohmann::json());
  if (!f.is_string() || !n.is_number_integer() || n.get<std::int64_t>() < 0) return false;
  file = f.get<std::string>();
  frame = n.get<std::int64_t>();
  return true;
}

bool CameraFrames::read(const nlohmann::json& reading, cv::Mat& bgr) {
  std::string file;
  std::int64_t frame = -1;
  if (!frame_of(reading, file, frame)) {
    why_ = "No camera frame was kept for this step.";
    return false;
  }
  if (!decode(file, frame, bgr)) return false;
  vision::HandLandmarks landmarks;
  if (landmarks_of(reading, landmarks)) vision::draw_hand_skeleton(bgr, landmarks);
  why_.clear();
  // The file's name after the recording's ("camera-1.avi"): the whole one seldom fits.
  const std::size_t camera = file.rfind(".camera-");
  caption_ = fmt::format("{}, frame {}",
                         camera == std::string::npos ? file : file.substr(camera + 1), frame);
  return true;
}

bool CameraFrames::decode(const std::string& file, std::int64_t frame, cv::Mat& bgr) {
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
  cv::Mat decoded;
  if (!video_.read(decoded) || decoded.empty()) {
    why_ = fmt::format("The camera video {} has no frame {}.", file, frame);
    open_file_.clear();  // opened again for the next frame asked for
    return false;
  }
  ++next_;
  bgr = decoded.clone();  // drawn on: the decoder may reuse its buffer
  return true;
}

}  // namespace mimi
