// A webcam session's kept camera frames read back for its replays (the viewer and the video
// export): the frame a step's reading names (its video_file and video_frame, beside the
// recording), with the hand the tracker found in it drawn over it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

namespace mimi {

class CameraFrames {
 public:
  explicit CameraFrames(const std::string& recording);

  // The frame a step's reading names, the tracked hand drawn, read on when it is the next in its
  // file and sought otherwise; false when the reading names none or it cannot be read, and why()
  // says which.
  bool read(const nlohmann::json& reading, cv::Mat& bgr);
  const std::string& why() const { return why_; }
  // "camera-1.avi, frame 60": the frame read last, its file named after the recording's name.
  const std::string& caption() const { return caption_; }

  // The file and frame a reading names; false when it names none.
  static bool frame_of(const nlohmann::json& reading, std::string& file, std::int64_t& frame);

 private:
  bool decode(const std::string& file, std::int64_t frame, cv::Mat& bgr);

  std::filesystem::path folder_;
  std::string open_file_;  // the video open in video_
  cv::VideoCapture video_;
  std::int64_t next_ = 0;  // the frame video_.read() gives next
  std::string why_, caption_;
};

}  // namespace mimi
