// `mimi study`: the desktop app of a study. The render loop (this thread) draws the setup screen,
// then the participant's screens and the experimenter's dashboard from a snapshot of the session
// each frame, and forwards the mouse or keyboard; the study runs on its own thread (the engine's
// StudySession), whose worker scores blocks in the background. The UI never waits on either.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace mimi {

struct StudyAppOptions {
  std::string config;  // empty: the task's default protocol
  std::string task = "cursor";
  std::string data_dir = "data";
  std::optional<int> participant;
  std::optional<std::uint64_t> seed;  // default: the participant number
  std::string device;  // mouse | keyboard | webcam | udp | sim; empty: the task's first device
  std::string camera = "0";  // webcam: a camera index or a video file
  std::string camera_size = "640x480";
  bool full_models = false;            // webcam: MediaPipe's full hand models
  bool save_camera_video = false;      // webcam: keep the camera's frames beside the recording
  std::string udp_host = "127.0.0.1";  // udp: the address to listen on for commands...
  int udp_port = 9870;                 // ...and its port
  std::string udp_from;                // udp: the one sender taken ("ip" or "ip:port"); empty: any
  std::string udp_state_to;  // "ip:port": stream the session's steps and stages there; empty: not
  std::string user;          // the simulated user's profile with device sim
  double intuitive_angle = 0.0;
  bool start = false;      // skip the setup screen (device sim implies it)
  std::string resume;      // resume this recording at once
  std::string screenshot;  // write a PNG of the window and exit...
  int after_frames = 30;   // ...this many frames after the screen below first shows, on it
  // The screen: setup, calibration, instructions, task, between_blocks, questionnaire, thanks or
  // stopped; empty: any.
  std::string screenshot_screen;
  bool dashboard = false;  // open the dashboard at once
  // The dashboard in a window of its own (on a display other than the participant's when there is
  // one), so the
  // participant's screen shows none of it; dashboard_screenshot: a PNG of that window, written in
  // the frame the screenshot above is.
  bool dashboard_window = false;
  std::string dashboard_screenshot;
  bool fullscreen = false;
  int display = 0;        // the participant's window goes on this display (SDL's numbering, from 0)
  double text_scale = 0;  // the participant screens' text size; 0: the config's text_scale
  bool exit_when_done = false;  // close once the session has ended (for scripts and tests)
  bool json = false;            // print a JSON report at exit
  int width = 1280, height = 800;
};

// Returns the exit status. Throws UsageError for bad options, std::runtime_error without a display.
int run_study_app(const StudyAppOptions& options);

}  // namespace mimi
