// The capture thread: a file that ends, sources that cannot open, the newest frame winning.
#include "vision/camera_capture.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "support/run_mimi.h"

namespace mimi::vision {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// n small frames, frame i a flat grey of level 4 i, so a frame's index can be read back.
std::filesystem::path numbered_video(const std::string& name, int n, double fps = 30.0) {
  const auto path = mimi::testing::scratch_dir(name) / "numbered.avi";
  cv::VideoWriter writer(path.string(), cv::CAP_OPENCV_MJPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, {64, 48});
  EXPECT_TRUE(writer.isOpened());
  for (int i = 0; i < n; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(4 * i)));
  return path;
}

int level(const cv::Mat& image) {
  return cvRound(cv::mean(image)[0] / 4.0);
}

// Takes frames until the source finishes; the indices taken.
std::vector<std::int64_t> drain(CameraCapture& capture, std::chrono::milliseconds pause = 0ms) {
  std::vector<std::int64_t> taken;
  std::int64_t last = -1;
  const auto deadline = Clock::now() + 20s;
  while (Clock::now() < deadline) {
    const auto frame = capture.wait_newer(last, 200ms);
    if (!frame) {
      if (capture.finished()) break;
      continue;
    }
    EXPECT_GT(frame->index, last);
    EXPECT_EQ(level(frame->image), frame->index);
    last = frame->index;
    taken.push_back(last);
    if (pause > 0ms) std::this_thread::sleep_for(pause);
  }
  return taken;
}

TEST(CameraCapture, AFileThatEndsSetsEnded) {
  CameraCapture capture(CaptureSource::video_file(numbered_video("capture_ends", 12), false));
  capture.start();
  const auto taken = drain(capture);
  EXPECT_EQ(capture.state(), CaptureState::ended);
  EXPECT_NE(capture.message().find("ended after 12 frames"), std::string::npos)
      << capture.message();
  EXPECT_EQ(capture.frames_read(), 12);
  ASSERT_FALSE(taken.empty());
  EXPECT_EQ(taken.back(), 11);  // the last frame is handed out even after the end
  EXPECT_EQ(capture.frames_dropped() + static_cast<std::int64_t>(taken.size()), 12);
  EXPECT_FALSE(capture.wait_newer(11, 10ms));
}

TEST(CameraCapture, MissingSourcesSetFailedWithAMessage) {
  for (const CaptureSource& source :
       {CaptureSource::video_file("/nonexistent/clip.avi"), CaptureSource::camera(63)}) {
    CameraCapture capture(source);
    capture.start();
    EXPECT_FALSE(capture.wait_newer(-1, 5s));
    EXPECT_EQ(capture.state(), CaptureState::failed) << source.describe();
    EXPECT_NE(capture.message().find(source.describe()), std::string::npos) << capture.message();
    EXPECT_FALSE(capture.message().empty());
  }
  // A file that is not a video.
  const auto junk = mimi::testing::scratch_dir("capture_junk") / "junk.avi";
  std::ofstream(junk) << "not a video";
  CameraCapture capture(CaptureSource::video_file(junk));
  capture.start();
  EXPECT_FALSE(capture.wait_newer(-1, 5s));
  EXPECT_EQ(capture.state(), CaptureState::failed);
  EXPECT_NE(capture.message().find("cannot read"), std::string::npos) << capture.message();
}

TEST(CameraCapture, TheNewestFrameWins) {
  // A consumer slower than the file: frames in between are dropped, never queued.
  CameraCapture capture(CaptureSource::video_file(numbered_video("capture_newest", 30), true));
  capture.start();
  const auto taken = drain(capture, 70ms);
  EXPECT_EQ(capture.state(), CaptureState::ended);
  ASSERT_GE(taken.size(), 3u);
  EXPECT_LT(taken.size(), 20u);
  EXPECT_GT(capture.frames_dropped(), 10);
  EXPECT_EQ(taken.back(), 29);
  int gaps = 0;
  for (size_t i = 1; i < taken.size(); ++i) gaps += taken[i] - taken[i - 1] > 1;
  EXPECT_GT(gaps, 0);
}

TEST(CameraCapture, PacedFilesPlayAtTheirFrameRate) {
  // 10 FPS: 100 ms between frames leaves a consumer on a busy (or sanitized) machine time to
  // take each one.
  CameraCapture capture(CaptureSource::video_file(numbered_video("capture_paced", 10, 10.0), true));
  const auto start = Clock::now();
  capture.start();
  const auto taken = drain(capture);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(taken.size(), 10u);  // a fast consumer gets every frame
  EXPECT_GT(seconds, 9 / 10.0 - 0.02);
  EXPECT_NEAR(capture.source_fps(), 10.0, 1e-6);
}

TEST(CameraCapture, StopJoinsARunningCapture) {
  CameraCapture capture(CaptureSource::video_file(numbered_video("capture_stop", 300), true));
  capture.start();
  ASSERT_TRUE(capture.wait_newer(-1, 5s));
  capture.stop();
  EXPECT_EQ(capture.state(), CaptureState::stopped);
  EXPECT_LT(capture.frames_read(), 300);
}

}  // namespace
}  // namespace mimi::vision
