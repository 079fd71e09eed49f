// The background tracker: a video file through capture and tracking threads to the snapshot and
// the command callback; a camera that cannot open.
#include "vision/hand_tracking_thread.h"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <opencv2/videoio.hpp>
#include <thread>

#include "support/run_mimi.h"
#include "vision_test_data.h"

namespace mimi::vision {
namespace {

using namespace std::chrono_literals;

HandTrackingOptions options_for(const CaptureSource& source) {
  HandTrackingOptions o;
  o.source = source;
  o.tracker.models_dir = testing::models_dir();
  return o;
}

// Polls until the status is one of the final ones or timeout passes.
HandSnapshot wait_until_done(const HandTrackingThread& thread, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  HandSnapshot s = thread.snapshot();
  while (std::chrono::steady_clock::now() < deadline && s.status != TrackingStatus::ended &&
         s.status != TrackingStatus::camera_failed) {
    std::this_thread::sleep_for(20ms);
    s = thread.snapshot();
  }
  return s;
}

TEST(HandTrackingThread, TracksAVideoFileToItsEnd) {
  SKIP_WITHOUT_HAND_DATA();
  const auto video = mimi::testing::scratch_dir("tracking_thread") / "moving_hand.avi";
  ASSERT_TRUE(testing::write_synthetic_video(video, 30));
  HandTrackingThread thread(options_for(CaptureSource::video_file(video, true)));
  std::atomic<int> calls{0}, with_hand{0};
  std::atomic<bool> in_range{true};
  thread.set_snapshot_callback([&](const HandSnapshot& snapshot) {
    ++calls;
    with_hand += snapshot.hand;
    if (snapshot.command.cwiseAbs().maxCoeff() > 1.0) in_range = false;
  });
  EXPECT_EQ(thread.snapshot().status, TrackingStatus::starting);
  thread.start();
  const HandSnapshot s = wait_until_done(thread, 20s);
  thread.stop();

  EXPECT_EQ(s.status, TrackingStatus::ended) << s.message;
  EXPECT_NE(s.message.find("ended after 30 frames"), std::string::npos) << s.message;
  // Paced at 30 FPS: how many frames the tracker keeps up with depends on the machine (Release
  // takes nearly all, TSan one in four; mimi bench hands measures it), so only the first and the
  // last, which are never dropped, are required here, and the rates need only be sane.
  EXPECT_GE(s.frames_tracked, 2);
  EXPECT_EQ(s.frames_tracked + s.frames_dropped, 30);
  EXPECT_EQ(s.frames_with_hand, s.frames_tracked);
  EXPECT_LE(s.palm_detections, 3);
  EXPECT_EQ(calls, s.frames_tracked);
  EXPECT_EQ(with_hand, s.frames_with_hand);
  EXPECT_TRUE(in_range);
  EXPECT_LE(s.command.cwiseAbs().maxCoeff(), 1.0f);
  EXPECT_GT(s.command.cwiseAbs().maxCoeff(), 0.0f);  // the hand's scale changes: distances vary
  EXPECT_GT(s.palm_score, 0.5f);
  EXPECT_GT(s.fps, 0.0);
  EXPECT_LE(s.fps, 1000.0);
  EXPECT_GT(s.mean_latency_ms, 0.0);
  EXPECT_LT(s.mean_latency_ms, 10000.0);
  EXPECT_EQ(s.frame_index, 29);
  ASSERT_FALSE(s.preview.empty());
  EXPECT_EQ(s.preview.cols, 320);
  EXPECT_EQ(s.preview.rows, 240);
  EXPECT_FALSE(thread.running());
  // The range the run built, for storing with the session.
  EXPECT_FALSE(thread.range().empty);
  EXPECT_TRUE((thread.range().max.array() > thread.range().min.array()).all());
}

// Kept frames go beside the recording, each file on from the last when it is full, and each
// snapshot names its frame's file and number there.
TEST(HandTrackingThread, KeptFramesGoOnInTheNextFileWhenOneIsFull) {
  SKIP_WITHOUT_HAND_DATA();
  const auto dir = mimi::testing::scratch_dir("tracking_thread_video");
  const auto video = dir / "moving_hand.avi";
  ASSERT_TRUE(testing::write_synthetic_video(video, 30));  // frames of about 30 KB
  const std::string recording = (dir / "p1.sqlite").string();
  HandTrackingOptions o = options_for(CaptureSource::video_file(video, true));
  o.save_video_beside = recording;
  o.video_file_bytes = 100'000;  // a few frames a file
  HandTrackingThread thread(o);
  std::vector<std::pair<std::string, std::int64_t>> named;  // on the tracking thread only
  thread.set_snapshot_callback(
      [&](const HandSnapshot& s) { named.emplace_back(s.video_file, s.video_frame); });
  thread.start();
  // The study's runner syncs the video from its own thread while frames keep coming, across
  // the switches to new files.
  std::atomic<bool> done{false};
  int syncs = 0, failed_syncs = 0;
  std::thread runner([&] {
    while (!done) {
      failed_syncs += !thread.sync_video();
      ++syncs;
      std::this_thread::sleep_for(5ms);
    }
  });
  const HandSnapshot s = wait_until_done(thread, 20s);
  done = true;
  runner.join();
  thread.stop();
  EXPECT_TRUE(thread.sync_video());  // stopped: every file is closed, so synced
  ASSERT_EQ(s.status, TrackingStatus::ended) << s.message;
  EXPECT_GT(syncs, 0);
  EXPECT_EQ(failed_syncs, 0);

  ASSERT_EQ(static_cast<std::int64_t>(named.size()), s.frames_tracked);
  std::map<std::string, std::int64_t> frames_in;  // file -> frames the snapshots named there
  for (const auto& [file, frame] : named) {
    EXPECT_EQ(frame, frames_in[file]++) << file << ": frames are numbered in order from 0";
    EXPECT_EQ(file.rfind("p1.sqlite.camera-", 0), 0u) << file;
  }
  if (s.frames_tracked >= 6) {
    EXPECT_GE(frames_in.size(), 2u);
  }
  for (const auto& [file, frames] : frames_in) {
    EXPECT_LE(std::filesystem::file_size(dir / file), 100'000u) << file;
    cv::VideoCapture kept((dir / file).string());
    EXPECT_EQ(kept.get(cv::CAP_PROP_FRAME_COUNT), frames) << file;
  }
  EXPECT_EQ(named.front().first, "p1.sqlite.camera-1.avi");
}

TEST(HandTrackingThread, ACameraThatCannotOpenIsReported) {
  SKIP_WITHOUT_HAND_DATA();
  HandTrackingThread thread(options_for(CaptureSource::camera(63)));
  thread.start();
  const HandSnapshot s = wait_until_done(thread, 10s);
  EXPECT_EQ(s.status, TrackingStatus::camera_failed);
  EXPECT_NE(s.message.find("camera 63"), std::string::npos) << s.message;
  EXPECT_EQ(s.frames_tracked, 0);
  EXPECT_TRUE(s.command.isZero());
  thread.stop();
}

TEST(HandTrackingThread, CalibrationPassesThroughToTheNormaliser) {
  SKIP_WITHOUT_HAND_DATA();
  HandTrackingThread thread(options_for(CaptureSource::camera(63)));
  FingerRange range;
  range.extend({10, 20, 30, 40});
  range.extend({110, 120, 130, 140});
  thread.set_range(range);
  EXPECT_FLOAT_EQ(thread.range().max[3], 140.0f);
  const nlohmann::json saved = thread.save_normaliser();
  EXPECT_TRUE(saved["fixed"].get<bool>());
  thread.begin_calibration();
  EXPECT_TRUE(thread.calibrating());
  EXPECT_FALSE(thread.end_calibration());  // no frames came
  EXPECT_FALSE(thread.calibrating());
  thread.load_normaliser(saved);
  EXPECT_FLOAT_EQ(thread.range().min[0], 10.0f);
}

TEST(HandTrackingThread, PreviewIsScaledAndMirrored) {
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  frame(cv::Rect(0, 0, 64, 48)).setTo(cv::Scalar(255, 255, 255));  // top-left corner
  const cv::Mat plain = make_preview(frame, nullptr, 160, false);
  const cv::Mat mirrored = make_preview(frame, nullptr, 160, true);
  ASSERT_EQ(plain.size(), cv::Size(160, 120));
  EXPECT_GT(plain.at<cv::Vec3b>(2, 2)[0], 200);
  EXPECT_GT(mirrored.at<cv::Vec3b>(2, 157)[0], 200);
  EXPECT_TRUE(make_preview(frame, nullptr, 0, false).empty());
}

}  // namespace
}  // namespace mimi::vision
