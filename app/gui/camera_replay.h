// A webcam session's kept camera frames in the replay viewer: the frame a step names (its
// reading's video_file and video_frame, beside the recording), with the hand the tracker found
// in it drawn over it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "app/gui/image_texture.h"

namespace mimi {

class CameraReplay {
 public:
  explicit CameraReplay(const std::string& recording);

  // The texture of the frame a step's reading names, decoded when it is not the one shown already
  // (read on when it is the next in its file, sought otherwise); null when the reading names no
  // frame or the frame cannot be read, and why() says which.
  ImTextureID show(const nlohmann::json& reading);
  const std::string& why() const { return why_; }
  // "FILE, frame N" for the frame shown.
  const std::string& caption() const { return caption_; }
  float aspect() const { return texture_.aspect(); }

 private:
  bool read_frame(const std::string& file, std::int64_t frame, cv::Mat& bgr);

  std::filesystem::path folder_;
  std::string open_file_;  // the video open in video_
  cv::VideoCapture video_;
  std::int64_t next_ = 0;  // the frame video_.read() gives next
  std::string shown_file_;
  std::int64_t shown_frame_ = -1;
  ImageTexture texture_;
  std::string why_, caption_;
};

}  // namespace mimi
