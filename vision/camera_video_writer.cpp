#include "vision/camera_video_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <utility>

namespace mimi::vision {
namespace {

// Where the header's running totals sit (the header below has a fixed layout).
constexpr long kRiffSize = 4, kAvihTotalFrames = 48, kStrhLength = 140, kMoviSize = 216;
constexpr std::uint32_t kMoviType = 220;  // idx1 offsets count from the movi list's type
constexpr std::uint32_t kHeaderBytes = 224;
constexpr std::uint32_t kHasIndex = 0x10, kKeyFrame = 0x10;

struct Bytes {
  std::vector<unsigned char> data;
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) data.push_back(static_cast<unsigned char>(v >> (8 * k)));
  }
  void u16(std::uint16_t v) {
    data.push_back(static_cast<unsigned char>(v));
    data.push_back(static_cast<unsigned char>(v >> 8));
  }
  void fourcc(const char* cc) { data.insert(data.end(), cc, cc + 4); }
};

// A new file's name is in its folder, which needs a sync of its own to outlast a power cut. Best
// effort: some file systems refuse to sync a folder, and the frames still go on.
void sync_folder(const std::filesystem::path& file) {
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// RIFF 'AVI ' { LIST 'hdrl' { avih, LIST 'strl' { strh, strf } }, LIST 'movi' { 00dc ... } }
Bytes avi_header(cv::Size size, double fps) {
  const auto w = static_cast<std::uint32_t>(size.width),
             h = static_cast<std::uint32_t>(size.height);
  const auto rate = static_cast<std::uint32_t>(std::lround(fps * 1000.0));  // frames per 1000 s
  Bytes b;
  b.fourcc("RIFF");
  b.u32(0);  // patched
  b.fourcc("AVI ");
  b.fourcc("LIST");
  b.u32(192);
  b.fourcc("hdrl");
  b.fourcc("avih");
  b.u32(56);
  b.u32(static_cast<std::uint32_t>(std::lround(1e6 / fps)));  // microseconds a frame
  b.u32(0);                                                   // max bytes per second
  b.u32(0);                                                   // padding granularity
  b.u32(kHasIndex);
  b.u32(0);  // total frames, patched
  b.u32(0);  // initial frames
  b.u32(1);  // streams
  b.u32(w * h * 3);
  b.u32(w);
  b.u32(h);
  for (int k = 0; k < 4; ++k) b.u32(0);
  b.fourcc("LIST");
  b.u32(116);
  b.fourcc("strl");
  b.fourcc("strh");
  b.u32(56);
  b.fourcc("vids");
  b.fourcc("MJPG");
  b.u32(0);     // flags
  b.u16(0);     // priority
  b.u16(0);     // language
  b.u32(0);     // initial frames
  b.u32(1000);  // scale: the rate is in frames per 1000 s
  b.u32(rate);
  b.u32(0);  // start
  b.u32(0);  // length in frames, patched
  b.u32(w * h * 3);
  b.u32(0xFFFFFFFFu);  // quality: the codec's default
  b.u32(0);            // sample size: frames vary
  b.u16(0);
  b.u16(0);
  b.u16(static_cast<std::uint16_t>(w));
  b.u16(static_cast<std::uint16_t>(h));
  b.fourcc("strf");
  b.u32(40);  // BITMAPINFOHEADER
  b.u32(40);
  b.u32(w);
  b.u32(h);
  b.u16(1);   // planes
  b.u16(24);  // bits a pixel, once decoded
  b.fourcc("MJPG");
  b.u32(w * h * 3);
  for (int k = 0; k < 4; ++k) b.u32(0);
  b.fourcc("LIST");
  b.u32(4);  // patched
  b.fourcc("movi");
  return b;
}

}  // namespace

CameraVideoWriter::CameraVideoWriter(const std::filesystem::path& path, cv::Size size, double fps,
                                     std::uint64_t max_bytes, int jpeg_quality)
    : path_(path),
      size_(size),
      max_bytes_(std::min(max_bytes, kMaxFileBytes)),
      quality_(jpeg_quality) {
  if (size.width <= 0 || size.height <= 0 || size.width > 0xFFFF || size.height > 0xFFFF)
    throw std::invalid_argument("camera video " + path.string() + ": frames of " +
                                std::to_string(size.width) + "x" + std::to_string(size.height));
  if (!(fps > 0.0 && fps <= 1000.0))
    throw std::invalid_argument("camera video " + path.string() + ": a frame rate of " +
                                std::to_string(fps));
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_)
    throw std::runtime_error("cannot create the camera video " + path.string() + " (" +
                             std::strerror(errno) + ")");
  const Bytes header = avi_header(size, fps);
  if (header.data.size() != kHeaderBytes) throw std::logic_error("AVI header layout");
  put(header.data.data(), header.data.size());
  if (std::fflush(file_) != 0) fail("write");
  sync_folder(path);
}

CameraVideoWriter::~CameraVideoWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor cannot report it; every frame written is in the file already.
  }
}

bool CameraVideoWriter::write(const cv::Mat& bgr) {
  if (!file_) throw std::runtime_error("camera video " + path_.string() + " is closed");
  if (bgr.size() != size_ || bgr.type() != CV_8UC3)
    throw std::invalid_argument("camera video " + path_.string() +
                                ": a frame of another size or type than the first");
  if (!cv::imencode(".jpg", bgr, jpeg_, {cv::IMWRITE_JPEG_QUALITY, quality_}))
    throw std::runtime_error("camera video " + path_.string() + ": a frame could not be encoded");
  const auto n = static_cast<std::uint32_t>(jpeg_.size());
  const std::uint32_t padded = n + (n & 1u);
  // The frame, the index still to be written and its own entry must all fit.
  if (end_ + 8 + padded + 8 + 16 * (index_.size() + 1) > max_bytes_) return false;
  const IndexEntry entry{static_cast<std::uint32_t>(end_) - kMoviType, n};
  Bytes chunk;
  chunk.fourcc("00dc");
  chunk.u32(n);
  put(chunk.data.data(), chunk.data.size());
  put(jpeg_.data(), n);
  if (padded != n) put("", 1);
  index_.push_back(entry);
  const auto end = static_cast<std::uint32_t>(end_);
  patch(kRiffSize, end - 8);
  patch(kMoviSize, end - kMoviSize - 4);
  patch(kAvihTotalFrames, static_cast<std::uint32_t>(index_.size()));
  patch(kStrhLength, static_cast<std::uint32_t>(index_.size()));
  if (std::fseek(file_, 0, SEEK_END) != 0 || std::fflush(file_) != 0) fail("write");
  return true;
}

void CameraVideoWriter::close() {
  if (!file_) return;
  Bytes idx1;
  idx1.fourcc("idx1");
  idx1.u32(static_cast<std::uint32_t>(16 * index_.size()));
  for (const IndexEntry& e : index_) {
    idx1.fourcc("00dc");
    idx1.u32(kKeyFrame);
    idx1.u32(e.offset);
    idx1.u32(e.size);
  }
  put(idx1.data.data(), idx1.data.size());
  patch(kRiffSize, static_cast<std::uint32_t>(end_) - 8);
  if (std::fflush(file_) != 0 || !sync()) fail("finish");
  std::FILE* f = std::exchange(file_, nullptr);
  if (std::fclose(f) != 0)
    throw std::runtime_error("cannot finish the camera video " + path_.string() + " (" +
                             std::strerror(errno) + ")");
}

bool CameraVideoWriter::sync() {
  return !file_ || ::fdatasync(::fileno(file_)) == 0;
}

void CameraVideoWriter::put(const void* data, std::size_t n) {
  if (std::fwrite(data, 1, n, file_) != n) fail("write");
  end_ += n;
}

void CameraVideoWriter::patch(long offset, std::uint32_t value) {
  Bytes b;
  b.u32(value);
  if (std::fseek(file_, offset, SEEK_SET) != 0 || std::fwrite(b.data.data(), 1, 4, file_) != 4)
    fail("update");
}

void CameraVideoWriter::fail(const char* what) {
  const int error = errno;
  std::FILE* f = std::exchange(file_, nullptr);
  if (f) std::fclose(f);
  throw std::runtime_error(std::string("cannot ") + what + " the camera video " + path_.string() +
                           " (" + std::strerror(error) + ")");
}

std::filesystem::path next_camera_video_path(const std::string& recording) {
  for (int n = 1;; ++n) {
    std::filesystem::path path = recording + ".camera-" + std::to_string(n) + ".avi";
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return path;
  }
}

}  // namespace mimi::vision
