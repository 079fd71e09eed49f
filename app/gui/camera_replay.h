// The replay viewer's camera frame: CameraFrames' frame of the step shown, on the GPU.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "app/camera_frames.h"
#include "app/gui/image_texture.h"

namespace mimi {

class CameraReplay {
 public:
  explicit CameraReplay(const std::string& recording) : frames_(recording) {}

  // The texture of the frame a step's reading names, decoded only when it is not the one shown
  // already; null when there is none, and why() says why.
  ImTextureID show(const nlohmann::json& reading);
  const std::string& why() const { return frames_.why(); }
  const std::string& caption() const { return frames_.caption(); }
  float aspect() const { return texture_.aspect(); }

 private:
  CameraFrames frames_;
  std::string shown_file_;
  std::int64_t shown_frame_ = -1;  // -1: none shown
  ImageTexture texture_;
};

}  // namespace mimi
