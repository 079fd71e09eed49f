// The experimenter's dashboard: an ImGui window over the participant view, toggled by F2 and
// hidden unless asked for, or filling a window of its own (--dashboard-window) on the
// experimenter's monitor. It shows the blocks' MI and ground-truth reward, for the cursor the
// GP posterior over theta, the current interface, progress, waits, frame times and the disk's free
// space, and holds pause, resume and abort (with a confirmation) and the experimenter's notes.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "app/gui/gui_window.h"
#include "app/gui/participant_screens.h"
#include "app/gui/session_link.h"
#include "app/session_files.h"
#include "engine/session_notes.h"

namespace mimi {

struct Dashboard {
  bool visible = false;
  bool own_window = false;  // it fills its own SDL window instead of floating over the task
  long blocks_version = -1;
  std::vector<BlockRecord> blocks;
  // The GP posterior over theta (cursor), recomputed when the blocks change.
  std::vector<double> gp_theta, gp_mean, gp_lo, gp_hi, obs_theta, obs_mi;
  // What watch_session follows: the session's pace since this run of it began (a resumed
  // session's earlier episodes ran at another time) and the recording's disk.
  double run_started_at = -1;
  double run_ended_at = -1;  // the clock stops when the session ends
  int episodes_before_run = 0;
  // Time paused (the experimenter's pause, a lost camera): not the session's pace, so the time
  // still to go leaves it out.
  double paused_seconds = 0;
  double paused_since = -1;
  SessionDiskUse disk;
  double disk_read_at = -1e9;
  bool disk_low_logged = false;
  // A line on the input device, when it has one to say (the udp stream), in amber if warning.
  std::string input_status;
  bool input_warning = false;
  // A line on the session streamed out (--udp-state-to), in amber once the network refused some.
  std::string output_status;
  bool output_warning = false;
  // The note being typed, and whether its field has the keyboard: the participant's keys (Space,
  // the keyboard device's) do not count meanwhile, nor does Enter end the calibration.
  std::array<char, 1024> note{};
  bool typing_note = false;
  // The participant's text size now (set by the app), and one the experimenter picked this frame
  // (0: none), which the app applies and records.
  double text_scale = 1.0;
  double text_scale_picked = 0;
  // Why a paused session may not resume now (a camera that failed: the episodes would record a
  // frozen command), set by the app each frame; empty: it may.
  std::string resume_blocked;
  // While the participant's window is on no lit monitor: a button for each lit monitor that
  // moves it there (set by the app each frame), and the one picked this frame (-1: none).
  std::vector<std::string> screen_moves;
  int screen_move_picked = -1;
  // While the participant's screen shows the camera's calibration (set by the app each frame):
  // the phase starts when the participant ends it, so the dashboard offers no Start meanwhile.
  bool calibrating = false;
  // While the participant's screen shows the questionnaire, its form (set by the app each frame;
  // null otherwise): the dashboard shows the answers as they are given and can give them for a
  // participant who cannot reach the screen.
  QuestionnaireForm* questionnaire = nullptr;
  bool typing_right_to_left = false;  // this frame: its strategy answer has the keyboard, RTL
};

// kStartForParticipant: the experimenter passes the instructions or a rest that may end, as the
// participant's Start would; kSubmitForParticipant: submits the questionnaire's complete form.
// kAbortAsked: the Abort question opened (the session waits meanwhile); kAbortDeclined: it was
// answered Keep running (or Escape).
enum class DashboardAction {
  kNone,
  kPause,
  kResume,
  kAbortAsked,
  kAbortDeclined,
  kAbort,
  kStartForParticipant,
  kSubmitForParticipant
};

// Follows the running session every frame (now in seconds), whether the window shows or not:
// its pace, and every 2 s the recording's disk; the moment the disk runs low is logged, since the
// experimenter may not be looking.
void watch_session(Dashboard& dash, const std::string& recording, const std::string& task,
                   const LiveView& view, bool paused, double now);
// Refreshes the cached blocks from the link and draws the window; a note written there goes to
// notes, stamped with where the session is. device_panel, when given, draws the input device's
// section (the camera) under the status lines.
DashboardAction draw_dashboard(Dashboard& dash, const SessionLink& link, const LiveView& view,
                               const FrameStats& frames, const std::string& recording, bool paused,
                               double now, NoteWriter& notes,
                               const std::function<void()>& device_panel = {});
// The dashboard's own window before a session starts (the setup screen is on the main window).
void draw_dashboard_before_session();

// The GP posterior of the latest phase-B optimizer over a 1-D space, told the newest score:
// fills the gp_* and obs_* curves (cleared when there is no phase-B block yet or the space is not
// 1-D).
void update_posterior_curve(Dashboard& dash);

}  // namespace mimi
