// The experimenter's setup screen: participant, task, input device, A/B order, data folder, seed,
// the unfinished sessions of that folder to resume, and Start. Validation messages show in the
// window; nothing starts until the choices make a valid session, and a participant ID that
// already has a session of the task in the folder must be confirmed first.
#pragma once

#include <array>
#include <cstring>
#include <future>
#include <string>
#include <vector>

#include "app/gui/gui_window.h"
#include "engine/study_config.h"
#include "engine/study_folder.h"

namespace mimi {

struct SetupForm {
  // Typed as 64-bit numbers, so that a mistyped 4294967298 stays what it is (and is refused)
  // rather than wrapping around to participant 2.
  long long participant = 0;
  std::string task = "cursor";
  std::string device = "mouse";       // mouse | keyboard | webcam | udp | sim
  std::array<char, 512> camera{'0'};  // webcam: a camera index, or a video file
  int camera_size = 0;                // webcam: an index into kCameraSizes
  bool full_models = false;        // webcam: MediaPipe's full hand models instead of the lite ones
  bool save_camera_video = false;  // webcam: keep the camera's frames beside the recording
  std::array<char, 64> udp_host{'1', '2', '7', '.', '0', '.', '0', '.', '1'};  // udp: listen here
  int udp_port = 9870;
  std::array<char, 64> udp_from{};      // udp: the one sender taken; empty: any
  std::string order = "participant";    // participant | AB | BA
  std::array<char, 512> config_path{};  // empty: the task's default protocol
  std::array<char, 512> data_dir{};
  long long seed = -1;                // -1: the participant number
  double text_scale = 0;              // the participant screens' text size; 0: the config's
  int display = 0;                    // the participant's window is on this display...
  std::vector<std::string> displays;  // ...one of these (display_names); chosen only from two
  std::string message;                // why the last Start or Resume failed, until the next
  // The data folder's recordings, read on a thread of its own (a folder of large recordings takes
  // a second): folder_ready while folder is the scan of the folder the form names now.
  StudyFolder folder;
  bool folder_ready = false;
  std::future<StudyFolder> scanning;
  std::string space_warning;  // the data folder's disk is nearly full (low_space_warning)
  double scanned_at = -1e9;   // when the last scan began and space_warning was refreshed (seconds)
  // The experimenter confirmed a new session for a participant who already has one; it holds for
  // that folder, task and participant only (run_again_for), so changing any asks again.
  bool run_again = false;
  std::string run_again_for;

  // The participant number when it is one a session may have (0 to 1000000), else -1.
  int participant_id() const {
    return participant >= 0 && participant <= kMostParticipant ? static_cast<int>(participant) : -1;
  }
  static constexpr long long kMostParticipant = 1000000;
};

// A text field's contents: up to its first NUL.
template <std::size_t N>
std::string text_of(const std::array<char, N>& buffer) {
  return std::string(buffer.data(), strnlen(buffer.data(), N));
}

// The input devices of a task, its default first (the simulated user is always one).
std::vector<std::string> devices_for(const std::string& task);

// The webcam resolutions offered, width x height.
inline constexpr int kCameraSizes[][2] = {{640, 480}, {1280, 720}, {320, 240}};

// What the experimenter chose: start a new session, or resume the recording at resume_path.
struct SetupChoice {
  bool start = false;
  std::string resume_path;
};
SetupChoice draw_setup(SetupForm& form, const GuiFonts& fonts, double now_seconds);

// The config the form names (its file, or the task's default), checked against the task; throws
// std::invalid_argument with the message for the window. form_config: with the form's text size
// if it chose one, the config a session starts with.
StudyConfig form_file_config(const SetupForm& form);
StudyConfig form_config(const SetupForm& form);
// The A/B order the form gives for its participant.
std::string form_order(const SetupForm& form, const StudyConfig& config);

}  // namespace mimi
