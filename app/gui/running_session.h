// A study session the app runs: its command source and devices, the runner thread, and what the
// render loop shares with it. Started from the setup screen's choices or resumed from a recording.
#pragma once

#include <SDL.h>

#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/gui/session_link.h"
#include "app/gui/setup_screen.h"
#include "app/gui/study_app.h"
#include "app/gui/webcam_input.h"
#include "app/session_files.h"
#include "engine/command_source.h"
#include "engine/session_notes.h"
#include "engine/study_session.h"
#include "engine/udp_command_stream.h"
#include "engine/udp_state_stream.h"

namespace mimi {

// A session being run: its source, its runner thread and what the render loop shares with it.
struct RunningSession {
  std::string path, device;
  std::unique_ptr<SessionLog> log;
  std::unique_ptr<CommandSource> source;
  LatestCommandSource* feed =
      nullptr;  // the device the render loop feeds; null for a simulated user
  std::unique_ptr<WebcamInput> webcam;  // with the webcam device; feeds `feed` from its own threads
  std::unique_ptr<UdpCommandStream> udp;      // with the udp device; feeds `feed` from its thread
  std::unique_ptr<UdpStateStream> state_out;  // with --udp-state-to; sends from the runner
  bool stream_lost = false;                   // udp: silent during an episode (watch_stream)
  bool display_lost = false;       // the participant's window is on no lit monitor (watch_display)
  std::vector<SDL_Rect> monitors;  // the lit monitors when last asked
  std::optional<SDL_Rect> misfit;  // the monitor a fullscreen window did not fill when last asked
  std::optional<SDL_Rect> fitted_to;  // the monitor it was last fitted to
  bool monitors_listed = false;       // RandR has listed a lit monitor: an empty list is then news
  double display_checked_at = -1;
  bool stream_ignored_reported = false, stream_foreign_reported = false,
       stream_interleaving_reported = false, stream_range_reported = false;
  std::unique_ptr<SessionLink> link;
  std::unique_ptr<StudySession> session;
  // The dashboard's notes; declared after session, so destroyed first: what is still queued is
  // written while the session holds the recording.
  std::unique_ptr<NoteWriter> notes;
  std::thread runner;
  int frames_posted = 0;  // frame intervals already summarised into events
  double text_scale = 1;  // the participant screens' text size now (text_scale_now)

  ~RunningSession() { stop(); }
  void stop() {
    webcam.reset();  // the tracker's and the stream's threads write into feed: they stop first
    udp.reset();
    if (!runner.joinable()) return;
    session->request_abort();
    link->abort();
    runner.join();
  }
};

// A new session from the setup form's choices (and the app's options), its runner started.
// Throws UsageError (a data folder that cannot be made) or what opening a device throws.
std::unique_ptr<RunningSession> start_new_session(const SetupForm& form, const StudyAppOptions& o);
// The unfinished recording at path, resumed from its last committed episode, its runner started.
std::unique_ptr<RunningSession> resume_session(const std::string& path, const StudyAppOptions& o);

// A new text size for the participant, from the next frame on; recorded as a `text_scale` event
// {"scale", "was", "by"} (by: "dashboard" or "option", --text-scale on resuming).
void change_text_scale(RunningSession& r, double scale, const std::string& by);

}  // namespace mimi
