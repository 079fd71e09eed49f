// The camera's frames kept beside a recording: a motion-JPEG AVI that is whole at every moment.
// Each frame is in the file (handed to the kernel) when write() returns, and the headers' sizes
// and frame counts are brought up to date with it, so a session killed at any instant, SIGKILL
// included, leaves a video that plays every frame its steps name. close() adds the idx1 index,
// which players that seek need. OpenCV's own writer keeps up to 32 KB back in a buffer (a kill
// loses the newest frames, which committed steps may name) and rounds the frame rate to an
// integer; this writer does neither.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace mimi::vision {

class CameraVideoWriter {
 public:
  // AVI 1.0 sizes are 32-bit: a file stops taking frames short of 4 GiB.
  static constexpr std::uint64_t kMaxFileBytes = 0xFFF00000u;

  // Creates the file for frames of `size` at `fps`, to hold at most max_bytes, and syncs its
  // folder so that its name lasts as well. Throws
  // std::runtime_error naming the file when it cannot be created, std::invalid_argument for an
  // empty size or a frame rate outside 0-1000.
  CameraVideoWriter(const std::filesystem::path& path, cv::Size size, double fps,
                    std::uint64_t max_bytes = kMaxFileBytes, int jpeg_quality = 95);
  ~CameraVideoWriter();  // close()
  CameraVideoWriter(const CameraVideoWriter&) = delete;
  CameraVideoWriter& operator=(const CameraVideoWriter&) = delete;

  // Appends an 8-bit BGR frame of the size given; false, writing nothing, when the file is full
  // (the frame goes in a file of its own). Throws std::invalid_argument for another size or type,
  // std::runtime_error when the disk refuses it.
  bool write(const cv::Mat& bgr);
  // Makes every frame written so far survive a power cut (fdatasync), as SQLite's commit does for
  // the steps that name them; false when the disk refuses it. A closed file is synced already.
  bool sync();
  // Writes the index, syncs and closes the file; again, or after a failed write, it does nothing.
  void close();

  std::int64_t frames() const { return static_cast<std::int64_t>(index_.size()); }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct IndexEntry {
    std::uint32_t offset, size;  // of the frame's chunk, from the movi list's type
  };
  void put(const void* data, std::size_t n);
  void patch(long offset, std::uint32_t value);
  [[noreturn]] void fail(const char* what);

  std::filesystem::path path_;
  cv::Size size_;
  std::uint64_t max_bytes_;
  int quality_;
  std::FILE* file_ = nullptr;
  std::uint64_t end_ = 0;  // bytes written
  std::vector<IndexEntry> index_;
  std::vector<unsigned char> jpeg_;
};

// RECORDING.camera-N.avi, N the smallest number (from 1) whose file does not exist yet.
std::filesystem::path next_camera_video_path(const std::string& recording);

}  // namespace mimi::vision
