// The webcam as a lander device: the hand tracker (vision/) on its own threads feeds the session's
// command source with the 4-D finger command and the hand's landmarks; the render loop polls it
// once a frame to record losses of the hand and camera failures as events, to pause the session
// when the camera fails, and to show the camera preview to the experimenter and the participant.
#pragma once

#include <imgui.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/gui/image_texture.h"
#include "engine/command_source.h"
#include "engine/study_session.h"
#include "vision/hand_tracking_thread.h"

namespace mimi {

struct WebcamSettings {
  std::string camera =
      "0";  // a camera index, or a video file (tests, replaying a recorded session)
  int width = 640, height = 480;
  bool full_models = false;  // MediaPipe's full models instead of the lite ones
  bool save_video = false;   // also keep the camera's frames, beside the recording

  // Stored in the recording's source description, and read back from it on resume.
  nlohmann::json to_json() const;
  static WebcamSettings from_json(const nlohmann::json& source);
};

// Throws std::invalid_argument for a camera that is neither an index nor an existing file.
vision::CaptureSource capture_source(const WebcamSettings& settings);

class WebcamInput {
 public:
  // Loads the models and starts the capture (throws with a message naming what is wrong: a
  // missing model and the command that rebuilds it, a bad camera). The calibrated range comes
  // from the feed's device state when a resumed session had one. With save_video the frames go
  // to RECORDING.camera-N.avi (N = 1, 2, ...: each start of the camera its own file).
  WebcamInput(const WebcamSettings& settings, LatestCommandSource& feed,
              const std::string& recording);
  ~WebcamInput();
  WebcamInput(const WebcamInput&) = delete;
  WebcamInput& operator=(const WebcamInput&) = delete;

  // Once a frame: reads the tracker's snapshot and records what changed in the session's events
  // (hand lost and found, camera failed). A failed camera pauses the session.
  void poll(StudySession& session);
  const vision::HandSnapshot& snapshot() const { return snapshot_; }
  bool camera_failed() const;
  // Opens the camera again after a failure; the session goes on at the new camera's first frame.
  void restart(StudySession& session);
  // Restarted, and no frame from the new camera yet: the session waits for it.
  bool waiting_for_first_frame() const { return resume_at_first_frame_; }

  // The participant opens the hand wide and pinches each finger while this runs.
  void begin_calibration();
  // Fixes the range, keeps it in the recording (device state and a "calibration" event); false
  // when no hand was seen meanwhile.
  bool end_calibration(StudySession& session);
  bool calibrating() const { return calibrating_; }
  bool calibrated() const { return calibrated_; }

  // The preview (skeleton drawn) as an ImGui texture, refreshed when a new frame came; null
  // before the first.
  ImTextureID preview_texture();
  float preview_aspect() const;  // width / height

 private:
  void start_tracking();

  WebcamSettings settings_;
  LatestCommandSource& feed_;
  std::string recording_;
  std::unique_ptr<vision::HandTrackingThread> tracking_;
  vision::HandSnapshot snapshot_;
  vision::TrackingStatus last_status_ = vision::TrackingStatus::starting;
  bool calibrating_ = false, calibrated_ = false;
  bool resume_at_first_frame_ = false;
  ImageTexture texture_;
  std::uint64_t texture_sequence_ = 0;
};

// The experimenter's camera window (beside the dashboard): the preview with the skeleton, the
// tracking status, FPS and latency, the command and the calibrated range; Restart after a failure.
void draw_camera_panel(WebcamInput& webcam, StudySession& session);
// What that window holds, drawn in the current ImGui window, the preview width pixels wide (the
// dashboard's own window has it as a section).
void draw_camera_status(WebcamInput& webcam, StudySession& session, float width);

// The participant's small preview in the window's lower right corner, with a warning while the
// hand is not seen.
void draw_participant_preview(WebcamInput& webcam, const ImFont* font);

}  // namespace mimi
