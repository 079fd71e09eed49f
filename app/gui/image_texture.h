// An OpenCV image on the GPU, for ImGui to draw: the camera preview, a replayed camera frame.
#pragma once

#include <GL/gl.h>
#include <imgui.h>

#include <opencv2/core.hpp>

namespace mimi {

class ImageTexture {
 public:
  ImageTexture() = default;
  ~ImageTexture();  // needs the GL context it was made in
  ImageTexture(const ImageTexture&) = delete;
  ImageTexture& operator=(const ImageTexture&) = delete;

  // Replaces the texture's pixels with an 8-bit BGR image.
  void upload(const cv::Mat& bgr);
  // Null before the first upload.
  ImTextureID id() const;
  float aspect() const { return height_ > 0 ? static_cast<float>(width_) / height_ : 1.0f; }

 private:
  GLuint texture_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace mimi
