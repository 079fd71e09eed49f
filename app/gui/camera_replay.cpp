#include "app/gui/camera_replay.h"

namespace mimi {

ImTextureID CameraReplay::show(const nlohmann::json& reading) {
  std::string file;
  std::int64_t frame = -1;
  if (CameraFrames::frame_of(reading, file, frame) && file == shown_file_ && frame == shown_frame_)
    return texture_.id();
  cv::Mat bgr;
  shown_frame_ = -1;
  if (!frames_.read(reading, bgr)) return nullptr;
  texture_.upload(bgr);
  shown_file_ = file;
  shown_frame_ = frame;
  return texture_.id();
}

}  // namespace mimi
