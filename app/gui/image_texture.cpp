#include "app/gui/image_texture.h"

#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace mimi {

ImageTexture::~ImageTexture() {
  if (texture_) glDeleteTextures(1, &texture_);
}

void ImageTexture::upload(const cv::Mat& bgr) {
  cv::Mat rgba;
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  if (!texture_) glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, rgba.cols, rgba.rows, 0, GL_RGBA, GL_UNSIGNED_BYTE,
               rgba.data);
  width_ = rgba.cols;
  height_ = rgba.rows;
}

ImTextureID ImageTexture::id() const {
  return texture_ ? reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(texture_)) : nullptr;
}

}  // namespace mimi
