// The webcam device's render-loop side, headless: a camera that fails pauses the session, and a
// restarted one lets it go on only once the new camera has given a frame.
#include "app/gui/webcam_input.h"

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "support/run_mimi.h"
#include "vision/vision_test_data.h"

namespace mimi {
namespace {

// Polls the webcam as the render loop does, until `done` or 30 s.
bool poll_until(WebcamInput& webcam, StudySession& session, const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    webcam.poll(session);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// Before the new camera's first frame the feed still holds the failed camera's last command:
// steps taken then recorded a frozen hand as live.
TEST(WebcamInput, ARestartedCameraLetsTheSessionGoOnAtItsFirstFrame) {
  SKIP_WITHOUT_HAND_DATA();
  const auto dir = testing::scratch_dir("webcam_restart");
  const auto video = dir / "short.avi";
  ASSERT_TRUE(vision::testing::write_synthetic_video(video, 20));
  SessionSetup setup;
  setup.config = default_study_config("lander");
  setup.source = {{"kind", "webcam"}};
  LatestCommandSource feed("webcam", 4);
  const std::string path = (dir / "s.sqlite").string();
  auto session = StudySession::create(path, setup, feed);
  WebcamSettings settings;
  settings.camera = video.string();
  WebcamInput webcam(settings, feed, path);

  ASSERT_TRUE(poll_until(webcam, *session, [&] { return webcam.camera_failed(); }));
  EXPECT_TRUE(session->paused());  // the video ended
  EXPECT_EQ(session->paused_by(), PausedBy::kCamera);
  webcam.restart(*session);
  EXPECT_FALSE(webcam.camera_failed());
  EXPECT_TRUE(session->paused());  // no frame of the new camera yet
  EXPECT_TRUE(webcam.waiting_for_first_frame());
  ASSERT_TRUE(poll_until(webcam, *session, [&] { return !webcam.waiting_for_first_frame(); }));
  EXPECT_FALSE(session->paused());
  EXPECT_LT(webcam.snapshot().frame_index, 19);  // the new camera's, not the old one's last
}

}  // namespace
}  // namespace mimi
