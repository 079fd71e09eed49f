// The kept camera video: whole when closed, and whole up to its newest frame when the app is
// killed before it could close it.
#include "vision/camera_video_writer.h"

#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include "support/run_mimi.h"

namespace mimi::vision {
namespace {

// Frame i: a flat grey of level 4 i, so a frame read back tells its number.
cv::Mat numbered_frame(int i) {
  return cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(4 * i));
}

// The levels of every frame a player (OpenCV's default backend, FFmpeg) reads from the file.
std::vector<int> read_levels(const std::filesystem::path& path) {
  cv::VideoCapture capture(path.string());
  std::vector<int> levels;
  for (cv::Mat frame; capture.read(frame) && !frame.empty();)
    levels.push_back(cvRound(cv::mean(frame)[0] / 4.0));
  return levels;
}

std::vector<int> zero_to(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

TEST(CameraVideoWriter, AClosedVideoHasEveryFrameItsSizeAndItsFrameRate) {
  const auto path = mimi::testing::scratch_dir("video_writer_closed") / "camera-1.avi";
  {
    CameraVideoWriter video(path, {64, 48}, 29.97);
    for (int i = 0; i < 25; ++i) video.write(numbered_frame(i));
    EXPECT_EQ(video.frames(), 25);
  }
  cv::VideoCapture capture(path.string());
  ASSERT_TRUE(capture.isOpened());
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_COUNT), 25);     // from the header and the index
  EXPECT_NEAR(capture.get(cv::CAP_PROP_FPS), 29.97, 1e-6);  // not rounded to 30
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_WIDTH), 64);
  EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_HEIGHT), 48);
  EXPECT_EQ(read_levels(path), zero_to(25));
  // The index lets a player seek.
  ASSERT_TRUE(capture.set(cv::CAP_PROP_POS_FRAMES, 17));
  cv::Mat frame;
  ASSERT_TRUE(capture.read(frame));
  EXPECT_EQ(cvRound(cv::mean(frame)[0] / 4.0), 17);
}

// What a SIGKILL leaves: the file as it stands after the last write(), never closed.
TEST(CameraVideoWriter, AVideoNeverClosedPlaysEveryFrameWritten) {
  const auto dir = mimi::testing::scratch_dir("video_writer_killed");
  const auto path = dir / "camera-1.avi", copy = dir / "as_killed.avi";
  CameraVideoWriter video(path, {64, 48}, 30.0);
  for (int n : {1, 2, 13, 40}) {
    while (video.frames() < n) video.write(numbered_frame(static_cast<int>(video.frames())));
    ASSERT_TRUE(video.sync());  // what the runner asks for before it commits an episode
    std::filesystem::copy_file(path, copy, std::filesystem::copy_options::overwrite_existing);
    EXPECT_EQ(read_levels(copy), zero_to(n)) << n << " frames written";
    cv::VideoCapture capture(copy.string());
    EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_COUNT), n) << "the header counts them as they come";
  }
}

TEST(CameraVideoWriter, AFullFileRefusesTheNextFrameAndStaysWhole) {
  const auto path = mimi::testing::scratch_dir("video_writer_full") / "camera-1.avi";
  CameraVideoWriter video(path, {64, 48}, 30.0, 4000);
  int written = 0;
  while (written < 100 && video.write(numbered_frame(written))) ++written;
  EXPECT_GT(written, 2);
  EXPECT_LT(written, 100);
  EXPECT_FALSE(video.write(numbered_frame(written)));  // still full
  video.close();
  EXPECT_LE(std::filesystem::file_size(path), 4000u);  // its index included
  EXPECT_EQ(read_levels(path), zero_to(written));
}

TEST(CameraVideoWriter, BadFramesAndPlacesAreClearErrors) {
  const auto dir = mimi::testing::scratch_dir("video_writer_bad");
  EXPECT_THROW(CameraVideoWriter(dir / "no_folder" / "v.avi", {64, 48}, 30.0), std::runtime_error);
  EXPECT_THROW(CameraVideoWriter(dir / "v.avi", {0, 48}, 30.0), std::invalid_argument);
  EXPECT_THROW(CameraVideoWriter(dir / "v.avi", {64, 48}, 0.0), std::invalid_argument);
  CameraVideoWriter video(dir / "v.avi", {64, 48}, 30.0);
  video.write(numbered_frame(1));
  EXPECT_THROW(video.write(cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(0))), std::invalid_argument);
  EXPECT_THROW(video.write(cv::Mat(48, 64, CV_8UC1, cv::Scalar::all(0))), std::invalid_argument);
  video.write(numbered_frame(2));  // a refused frame changes nothing
  video.close();
  video.close();  // again: nothing
  EXPECT_THROW(video.write(numbered_frame(3)), std::runtime_error);
  EXPECT_EQ(read_levels(dir / "v.avi"), std::vector<int>({1, 2}));
  try {
    CameraVideoWriter(dir / "no_folder" / "v.avi", {64, 48}, 30.0);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_folder/v.avi"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mimi::vision
