#include "app/gui/study_app.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "app/cli_util.h"
#include "app/gui/dashboard.h"
#include "app/gui/display_watch.h"
#include "app/gui/gui_window.h"
#include "app/gui/participant_screens.h"
#include "app/gui/session_link.h"
#include "app/gui/setup_screen.h"
#include "app/gui/text_check.h"
#include "app/gui/webcam_input.h"
#include "app/session_files.h"
#include "engine/session_notes.h"
#include "engine/study_folder.h"
#include "engine/study_session.h"
#include "engine/udp_command_stream.h"
#include "engine/udp_state_stream.h"

namespace mimi {

namespace {
using Clock = std::chrono::steady_clock;

// How long a simulated participant looks at a screen that waits for a person: as long as the
// between-block screen lasts (at least a moment, so that it can be seen).
double simulated_gate_seconds(const StudyConfig& config) {
  return std::max(0.2, config.between_block_seconds);
}

// The gate a simulated participant leaves for the app to pass: the one being screenshotted.
std::string held_gate(const StudyAppOptions& o) {
  if (o.screenshot.empty()) return "";
  const std::string& s = o.screenshot_screen;
  return s == "instructions" || s == "questionnaire" || s == "rest" ? s : "";
}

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
       stream_interleaving_reported = false;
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

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return buf;
}

// The worker leaves a core to the render loop: a participant's display must not stutter.
void leave_a_core_for_the_display(StudyConfig& config) {
  if (config.threads == 0)
    config.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
}

// The session's steps and stages to another program, with --udp-state-to: made before the
// recording, attached after the link (start_runner).
std::unique_ptr<UdpStateStream> open_state_stream(const StudyAppOptions& o) {
  if (o.udp_state_to.empty()) return nullptr;
  auto stream = std::make_unique<UdpStateStream>(o.udp_state_to);
  spdlog::info("streaming the session's steps and stages to UDP {}", stream->address());
  return stream;
}

void start_runner(RunningSession& r) {
  r.link->attach(*r.session);
  if (r.state_out) {
    r.state_out->attach(*r.session);
    r.session->post_event("state_stream", nlohmann::json({{"to", r.state_out->address()}}).dump());
  }
  r.runner = std::thread([&r] {
    try {
      const bool finished = r.session->run();
      r.link->ended(finished, "");
    } catch (const std::exception& e) {
      spdlog::error("the session stopped: {}", e.what());
      r.link->ended(false, e.what());
    }
  });
}

WebcamSettings webcam_settings(const SetupForm& form) {
  WebcamSettings w;
  w.camera = text_of(form.camera);
  w.width = kCameraSizes[form.camera_size][0];
  w.height = kCameraSizes[form.camera_size][1];
  w.full_models = form.full_models;
  w.save_video = form.save_camera_video;
  return w;
}

UdpStreamSettings udp_settings(const SetupForm& form) {
  UdpStreamSettings s;
  s.host = text_of(form.udp_host);
  s.port = form.udp_port;
  s.from = text_of(form.udp_from);
  return s;
}

// Listens for the stream's commands; before the recording is made, so that an address in use
// leaves nothing behind.
std::unique_ptr<UdpCommandStream> open_stream(const UdpStreamSettings& s, int dim,
                                              LatestCommandSource& feed) {
  auto stream = std::make_unique<UdpCommandStream>(s, dim, feed);
  spdlog::info("listening for commands ({} numbers a datagram) on UDP {}{}", dim, stream->address(),
               s.from.empty() ? "" : ", from " + s.from + " alone");
  return stream;
}

// The participant's text size in a recording: the last the experimenter chose (a readable
// `text_scale` event), else the config's.
double text_scale_now(const StudySession& session) {
  double scale = session.setup().config.text_scale;
  for (const auto& [kind, detail] : session.recorder().events()) {
    const nlohmann::json j =
        kind == "text_scale" ? nlohmann::json::parse(detail, nullptr, false) : nlohmann::json();
    if (j.is_object() && j.contains("scale") && j["scale"].is_number()) {
      const double x = j["scale"].get<double>();
      if (x >= kMinTextScale && x <= kMaxTextScale) scale = x;
    }
  }
  return scale;
}

// A new text size for the participant, from the next frame on; recorded as a `text_scale` event
// {"scale", "was", "by"} (by: "dashboard" or "option", --text-scale on resuming).
void change_text_scale(RunningSession& r, double scale, const std::string& by) {
  if (scale == r.text_scale) return;
  spdlog::info("the participant's text size is now {} (was {}), set by the {}", percent_text(scale),
               percent_text(r.text_scale), by);
  r.session->post_event(
      "text_scale", nlohmann::json({{"scale", scale}, {"was", r.text_scale}, {"by", by}}).dump());
  r.text_scale = scale;
}

enum class CloseAnswer { kNone, kStop, kKeep };

// Asked when the participant's window is closed by hand during a session. kStop: close (the
// session stops as an abort does; it can be resumed).
CloseAnswer draw_close_question() {
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal("Stop the session?", nullptr, ImGuiWindowFlags_AlwaysAutoResize))
    return CloseAnswer::kNone;
  ImGui::TextUnformatted("A session is running, and closing this window stops it.");
  ImGui::TextUnformatted("The episode in progress is dropped; every finished episode stays");
  ImGui::TextUnformatted("recorded, and the session can be resumed from the setup screen.");
  CloseAnswer answer = CloseAnswer::kNone;
  if (ImGui::Button("Stop the session and close", ImVec2(260, 0))) answer = CloseAnswer::kStop;
  ImGui::SameLine();
  if (ImGui::Button("Keep running", ImVec2(160, 0))) answer = CloseAnswer::kKeep;
  if (answer != CloseAnswer::kNone) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
  return answer;
}

std::unique_ptr<RunningSession> start_new(const SetupForm& form, const StudyAppOptions& o) {
  auto r = std::make_unique<RunningSession>();
  SessionSetup setup;
  setup.config = form_config(form);
  leave_a_core_for_the_display(setup.config);
  setup.participant = form.participant;
  setup.phase_order = form_order(form, setup.config);
  setup.seed = form.seed >= 0 ? static_cast<std::uint64_t>(form.seed)
                              : static_cast<std::uint64_t>(form.participant);
  const std::string dir = text_of(form.data_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir))
    throw UsageError("data folder (--data-dir) " + dir + ": " +
                     (std::filesystem::exists(dir) ? std::string("not a folder")
                                                   : "cannot create the folder: " + ec.message()));
  r->path = new_recording_path(dir, form.participant, form.task, timestamp());
  r->device = form.device;
  if (form.device == "sim") {
    const std::string user =
        o.user.empty() ? (form.task == "cursor" ? "adaptive" : "pilot") : o.user;
    setup.source =
        sim_source_description(form.task, user, o.intuitive_angle, setup.seed * 1000003 + 17);
    setup.paced = true;
  } else {
    setup.source = device_source_description(form.device, form.task == "cursor" ? 2 : 4);
    if (form.device == "webcam") setup.source.update(webcam_settings(form).to_json());
    if (form.device == "udp") setup.source.update(udp_settings(form).to_json());
  }
  r->source = source_from(setup.source);
  r->feed = dynamic_cast<LatestCommandSource*>(r->source.get());
  if (form.device == "udp")
    r->udp = open_stream(udp_settings(form), setup.source["dim"].get<int>(), *r->feed);
  r->state_out = open_state_stream(o);
  if (form.device == "webcam") {
    r->webcam = std::make_unique<WebcamInput>(webcam_settings(form), *r->feed,
                                              r->path);  // models and camera, or throws
    r->webcam->begin_calibration();
  }
  const std::vector<FolderSession> earlier = sessions_of(
      form.folder_ready && form.folder.dir == dir ? form.folder : scan_study_folder(dir), form.task,
      form.participant);
  r->log = std::make_unique<SessionLog>(r->path);
  warn_if_disk_is_nearly_full(r->path, form.task,
                              form.device == "webcam" && form.save_camera_video);
  // The setup screen asks before this; a session started from the command line is told.
  if (!earlier.empty())
    spdlog::warn(
        "participant {} already has {} {} session(s) in {} (the newest {}: {}); this one "
        "is recorded beside them",
        form.participant, earlier.size(), form.task, dir, earlier.front().state,
        earlier.front().path);
  r->link = std::make_unique<SessionLink>(
      form.device == "sim" ? simulated_gate_seconds(setup.config) : 0.0, held_gate(o));
  r->session = StudySession::create(r->path, setup, *r->source);
  r->text_scale = setup.config.text_scale;
  r->notes = std::make_unique<NoteWriter>(r->path, std::vector<SessionNote>{});
  spdlog::info("session {}: participant {}, task {}, device {}, order {}, seed {}", r->path,
               form.participant, form.task, form.device, setup.phase_order, setup.seed);
  start_runner(*r);
  return r;
}

std::unique_ptr<RunningSession> start_resume(const std::string& path, const StudyAppOptions& o) {
  auto r = std::make_unique<RunningSession>();
  r->path = path;
  const SessionRecord s = Recorder::open(path).session();
  r->source = source_from(s.source);
  r->feed = dynamic_cast<LatestCommandSource*>(r->source.get());
  r->device = r->feed ? r->feed->name() : "sim";
  if (r->device == "udp")
    r->udp = open_stream(UdpStreamSettings::from_json(s.source), s.source.at("dim").get<int>(),
                         *r->feed);
  r->state_out = open_state_stream(o);
  r->log = std::make_unique<SessionLog>(path);
  r->session = StudySession::resume(path, *r->source);
  r->text_scale = text_scale_now(*r->session);
  if (o.text_scale > 0) change_text_scale(*r, o.text_scale, "option");
  {  // notes the last run could not record (a full disk) go in first, where they were written
    Recorder notes_recorder = Recorder::open(path);
    recover_unsaved_notes(notes_recorder);
  }
  r->notes = std::make_unique<NoteWriter>(path, notes_of(r->session->recorder()));
  warn_if_disk_is_nearly_full(
      path, s.task, r->device == "webcam" && WebcamSettings::from_json(s.source).save_video);
  if (r->device == "webcam") {
    // The calibrated range came back with the source's state; without one, calibrate again.
    r->webcam = std::make_unique<WebcamInput>(WebcamSettings::from_json(s.source), *r->feed, path);
    if (!r->webcam->calibrated()) r->webcam->begin_calibration();
  }
  r->link = std::make_unique<SessionLink>(
      r->feed ? 0.0 : simulated_gate_seconds(r->session->setup().config), held_gate(o));
  if (!r->feed) r->session->set_paced(true);
  spdlog::info("resuming {} (participant {}, task {})", path, s.participant, s.task);
  start_runner(*r);
  return r;
}

bool same_rect(const std::optional<SDL_Rect>& a, const SDL_Rect& b) {
  return a && SDL_RectEquals(&*a, &b);
}

// A fullscreen participant's window that does not fill the monitor under it (that monitor was
// replaced by another, or its mode changed: SDL keeps the window as it was, with part of the task
// off the screen or part of the screen bare) is fitted to it, once the same misfit is seen twice
// in a row (a window going fullscreen takes a moment), and once per monitor (a window manager
// that sizes the window its own way is not fought).
void fit_to_monitor(RunningSession& r, GuiWindow& window, const SDL_Rect& rect,
                    const std::optional<SDL_Rect>& under) {
  const bool misfit = under && window.fullscreen() && !SDL_RectEquals(&rect, &*under);
  if (!misfit) {
    r.misfit.reset();
    return;
  }
  const bool seen_before = same_rect(r.misfit, *under);
  r.misfit = under;
  if (!seen_before || same_rect(r.fitted_to, *under)) return;
  r.fitted_to = under;
  window.move_to_monitor(*under);
  spdlog::info("the participant's monitor is now {}x{} at {},{}: the screen was fitted to it",
               under->w, under->h, under->x, under->y);
  r.session->post_event("screen_fitted",
                        nlohmann::json({{"monitor", {under->x, under->y, under->w, under->h}},
                                        {"window", {rect.x, rect.y, rect.w, rect.h}}})
                            .dump());
}

// Pauses the session when the participant's window is left on no lit monitor (a cable pulled, a
// monitor switched off, the desktop's only one included: the participant no longer sees the task)
// and records when it is lost and found again. The experimenter resumes once the participant sees
// the task again. Asked twice a second.
void watch_display(RunningSession& r, const LiveView& view, GuiWindow& window, double now) {
  if (view.ended || now < r.display_checked_at + 0.5) return;
  r.display_checked_at = now;
  const std::optional<std::vector<SDL_Rect>> monitors = lit_monitors(window.sdl());
  if (!monitors || (monitors->empty() && !r.monitors_listed)) return;
  r.monitors_listed = true;
  r.monitors = *monitors;
  const SDL_Rect rect = window_rect(window.sdl());
  const std::optional<SDL_Rect> under = monitor_under(rect, *monitors);
  fit_to_monitor(r, window, rect, under);
  const bool shown = under.has_value();
  if (shown != r.display_lost) return;
  r.display_lost = !shown;
  const std::string detail =
      nlohmann::json({{"window", {rect.x, rect.y, rect.w, rect.h}}, {"monitors", monitors->size()}})
          .dump();
  if (r.display_lost) {
    spdlog::warn("the participant's window is on no lit monitor: the session is paused");
    r.session->post_event("display_lost", detail);
    if (!r.session->paused()) r.session->set_paused(true, PausedBy::kDisplay);
  } else {
    spdlog::info("the participant's window is on a lit monitor again");
    r.session->post_event("display_found", detail);
  }
}

// Follows the udp stream each frame: records the first datagram it could not read, the first sign
// of two programs streaming at once, and when it falls silent during an episode (no command for
// over a second, or none yet) and comes back; and says so on the dashboard.
void watch_stream(RunningSession& r, const LiveView& view, Dashboard& dash) {
  const UdpStreamStatus s = r.udp->status();
  if (s.ignored > 0 && !r.stream_ignored_reported) {
    spdlog::warn("UDP {}: {} (such datagrams are ignored)", r.udp->address(), s.first_problem);
    r.session->post_event("stream_ignored", nlohmann::json({{"problem", s.first_problem}}).dump());
    r.stream_ignored_reported = true;
  }
  if (s.foreign > 0 && !r.stream_foreign_reported) {
    spdlog::warn("UDP {}: {} sends commands too; only {}'s are taken", r.udp->address(),
                 s.foreign_sender, r.udp->only_from());
    r.session->post_event("stream_foreign", nlohmann::json({{"sender", s.foreign_sender}}).dump());
    r.stream_foreign_reported = true;
  }
  if (s.interleaved > 0 && !r.stream_interleaving_reported) {
    spdlog::warn("UDP {}: two programs are sending commands at once ({}): stop one",
                 r.udp->address(), s.interleaving);
    r.session->post_event("stream_interleaved",
                          nlohmann::json({{"senders", s.interleaving}}).dump());
    r.stream_interleaving_reported = true;
  }
  const bool silent = s.seconds_since_last < 0 || s.seconds_since_last > 1.0;
  const bool in_episode = view.started && !view.ended && !r.session->paused() &&
                          view.progress.stage == SessionStage::kEpisode;
  if (silent && in_episode && !r.stream_lost) {
    spdlog::warn("UDP {}: {}", r.udp->address(),
                 s.received ? "no command for over a second" : "no command yet");
    r.session->post_event("stream_lost", nlohmann::json({{"received", s.received}}).dump());
    r.stream_lost = true;
  } else if (r.stream_lost && !silent) {
    spdlog::info("UDP {}: commands again", r.udp->address());
    r.session->post_event("stream_found", nlohmann::json({{"received", s.received}}).dump());
    r.stream_lost = false;
  }
  dash.input_warning = r.stream_lost || s.interleaved > 0;
  dash.input_status = fmt::format(
      "Commands: UDP {}{}, {} received{}", r.udp->address(),
      r.udp->only_from().empty() ? "" : " (from " + r.udp->only_from() + " alone)", s.received,
      s.received ? fmt::format(", {:.0f} a second (the last from {}, {:.0f} ms ago)", s.per_second,
                               s.sender, 1000 * s.seconds_since_last)
                 : "");
  if (s.ignored)
    dash.input_status += fmt::format("; {} ignored, the last: {}", s.ignored, s.last_problem);
  if (s.foreign)
    dash.input_status += fmt::format("; {} from other senders ignored (the last from {})",
                                     s.foreign, s.foreign_sender);
  if (s.interleaved)
    dash.input_status += fmt::format("; two programs are sending at once ({})", s.interleaving);
}

// The mouse command of DESIGN.md: the unit vector from the window centre to the pointer, y up.
// SDL reads the pointer relative to the window it is over, the dashboard's among them; over none
// of ours, there is no new command (the last one holds). SDL's global pointer state is no help:
// on X11 it lags pointers moved by XTest (xdotool).
std::optional<Eigen::VectorXd> mouse_command(const GuiWindow& window) {
  SDL_Window* over = SDL_GetMouseFocus();
  if (!over) return std::nullopt;
  int x = 0, y = 0;
  SDL_GetMouseState(&x, &y);
  if (over != window.sdl()) {
    int over_x = 0, over_y = 0, left = 0, top = 0;
    SDL_GetWindowPosition(over, &over_x, &over_y);
    SDL_GetWindowPosition(window.sdl(), &left, &top);
    x += over_x - left, y += over_y - top;
  }
  const ImVec2 size = window.size();
  Eigen::Vector2d v(x - size.x / 2.0, size.y / 2.0 - y);
  const double n = v.norm();
  return n > 0 ? Eigen::VectorXd(v / n) : Eigen::VectorXd(Eigen::Vector2d::Zero());
}

// Four key pairs, one command dimension each, -1..1 (0 at rest).
Eigen::VectorXd keyboard_command() {
  const Uint8* k = SDL_GetKeyboardState(nullptr);
  const auto axis = [&](SDL_Scancode minus, SDL_Scancode plus) {
    return double(k[plus]) - double(k[minus]);
  };
  Eigen::VectorXd v(4);
  v << axis(SDL_SCANCODE_A, SDL_SCANCODE_D), axis(SDL_SCANCODE_S, SDL_SCANCODE_W),
      axis(SDL_SCANCODE_J, SDL_SCANCODE_L), axis(SDL_SCANCODE_K, SDL_SCANCODE_I);
  return v;
}

// Which participant screen the view calls for.
std::string screen_of(const LiveView& v) {
  if (v.ended) return v.finished ? "thanks" : "stopped";
  if (v.waiting_for == "instructions") return "instructions";
  if (v.waiting_for == "questionnaire") return "questionnaire";
  if (v.waiting_for == "rest") return "rest";
  if (!v.started) return "task";
  switch (v.progress.stage) {
    case SessionStage::kInstructions:
      return "instructions";
    case SessionStage::kEpisode:
      return "task";
    case SessionStage::kBetweenBlocks:
    case SessionStage::kRest:
    case SessionStage::kQuestionnaire:
      return "between_blocks";
    case SessionStage::kFinished:
      return "thanks";
    case SessionStage::kAborted:
      return "stopped";
  }
  return "task";
}

// Posts the frame times since the last post into the session's events.
void post_frame_times(RunningSession& r, const FrameStats& frames) {
  const auto& all = frames.intervals_ms;
  if (static_cast<int>(all.size()) <= r.frames_posted) return;
  const FrameStats recent{{all.begin() + r.frames_posted, all.end()}};
  r.frames_posted = static_cast<int>(all.size());
  r.session->post_event("frame_times", recent.summary().dump());
}
}  // namespace

int run_study_app(const StudyAppOptions& o) {
  if (o.task != "cursor" && o.task != "lander") throw UsageError("--task must be cursor or lander");
  SetupForm form;
  form.task = o.task;
  form.participant = o.participant.value_or(0);
  form.seed = o.seed ? static_cast<int>(*o.seed) : -1;
  form.text_scale = o.text_scale;
  std::snprintf(form.config_path.data(), form.config_path.size(), "%s", o.config.c_str());
  std::snprintf(form.data_dir.data(), form.data_dir.size(), "%s", o.data_dir.c_str());
  if (!o.config.empty()) {
    const StudyConfig c =
        load_study_config(o.config);  // a bad file is a usage error before any window
    form.task = c.task;
  }
  const std::vector<std::string> devices = devices_for(form.task);
  form.device = o.device.empty() ? devices.front() : o.device;
  if (std::find(devices.begin(), devices.end(), form.device) == devices.end())
    throw UsageError("--device " + form.device + " is not an input of the " + form.task + " task");
  if (!o.resume.empty() && !std::filesystem::exists(o.resume))
    throw UsageError("--resume " + o.resume + ": no such file");
  std::snprintf(form.camera.data(), form.camera.size(), "%s", o.camera.c_str());
  for (int i = 0; i < static_cast<int>(std::size(kCameraSizes)); ++i)
    if (o.camera_size ==
        std::to_string(kCameraSizes[i][0]) + "x" + std::to_string(kCameraSizes[i][1]))
      form.camera_size = i;
  form.full_models = o.full_models;
  form.save_camera_video = o.save_camera_video;
  std::snprintf(form.udp_host.data(), form.udp_host.size(), "%s", o.udp_host.c_str());
  form.udp_port = o.udp_port;
  std::snprintf(form.udp_from.data(), form.udp_from.size(), "%s", o.udp_from.c_str());
  if (o.after_frames < 1) throw UsageError("--after-frames must be at least 1");
  if (!o.dashboard_screenshot.empty() && (!o.dashboard_window || o.screenshot.empty()))
    throw UsageError("--dashboard-screenshot needs --dashboard-window and --screenshot");

  GuiWindow window("MIMI Studio", o.width, o.height, o.display);
  window.add_glyphs(o.config + o.data_dir);  // the setup screen shows both paths
  if (o.fullscreen) window.set_fullscreen(true);
  // The participant's display, which the setup screen may change: placed_on is where the app last
  // put the window (a window dragged elsewhere stays there until another display is chosen).
  form.display = window.display();
  form.displays = display_names(window.sdl());
  double displays_listed_at = 0;  // refreshed once a second: a monitor can go dark
  int placed_on = form.display;
  std::unique_ptr<RunningSession> running;
  Dashboard dash;
  dash.visible = o.dashboard;
  // The dashboard's own window, opened and closed between frames (F3 moves the dashboard there
  // and back).
  std::unique_ptr<GuiWindow> dash_window;
  const auto own_dashboard_window = [&](bool on) {
    dash_window =
        on ? std::make_unique<GuiWindow>("MIMI Studio: experimenter dashboard", 640, 900, window)
           : nullptr;
    dash.own_window = on;
    dash.visible = true;
  };
  if (o.dashboard_window) own_dashboard_window(true);
  QuestionnaireForm questionnaire;
  const auto app_start = Clock::now();
  const auto seconds = [&] {
    return std::chrono::duration<double>(Clock::now() - app_start).count();
  };

  // Starts what the options ask for before the first frame (a bad recording is a usage error).
  if (!o.resume.empty())
    running = start_resume(o.resume, o);
  else if (o.start || form.device == "sim")
    running = start_new(form, o);

  long screenshot_trigger = -1;  // the frame the screenshot's screen first showed
  bool screenshot_taken = false;
  double ended_at = -1;  // when the session ended (app seconds); -1 while it runs
  int last_block_posted = -1;
  const RunningSession* texts_checked = nullptr;  // the session whose texts were checked
  bool open = true;
  bool ask_to_close = false;
  std::string shown_screen;  // the participant's screen in the last frame
  const auto submit_questionnaire = [&] {
    QuestionnaireAnswers answers;
    answers.likert = questionnaire.likert;
    answers.strategy = questionnaire.strategy.data();
    running->link->submit(answers);
  };
  std::optional<SDL_Rect> move_participant_to;  // picked on the dashboard, done between frames
  const auto on_dashboards_monitor = [&](const SDL_Rect& m) {
    return dash_window && shown_on_a_monitor(window_rect(dash_window->sdl()), {m});
  };
  // The experimenter's part of a frame, in whichever window the dashboard is: the camera, the
  // dashboard, and what its buttons ask for.
  const auto draw_experimenter = [&](const LiveView& view) {
    WebcamInput* webcam = running->webcam.get();
    std::function<void()> camera_section;
    if (webcam && dash.own_window)
      camera_section = [&] {
        if (ImGui::CollapsingHeader("Camera", ImGuiTreeNodeFlags_DefaultOpen))
          draw_camera_status(*webcam, *running->session, 320.0f);
      };
    else if (webcam && dash.visible)
      draw_camera_panel(*webcam, *running->session);
    dash.text_scale = running->text_scale;
    dash.resume_blocked =
        running->display_lost
            ? "The participant's screen is on no monitor (unplugged or switched off?): bring it "
              "back, or move it to a lit monitor, to resume."
        : webcam && webcam->camera_failed()
            ? "The camera has failed: restart it (Camera) to resume."
            : "";
    dash.screen_moves.clear();
    if (running->display_lost)
      for (std::size_t i = 0; i < running->monitors.size(); ++i) {
        const SDL_Rect& m = running->monitors[i];
        dash.screen_moves.push_back(
            on_dashboards_monitor(m)
                ? fmt::format("Move the participant's screen here (monitor {}, {}x{})", i + 1, m.w,
                              m.h)
                : fmt::format("Move the participant's screen to monitor {} ({}x{} at {},{})", i + 1,
                              m.w, m.h, m.x, m.y));
      }
    switch (draw_dashboard(dash, *running->link, view, window.frames(), running->path,
                           running->session->paused(), seconds(), *running->notes,
                           camera_section)) {
      case DashboardAction::kPause:
      case DashboardAction::kResume:
        running->session->set_paused(!running->session->paused());
        break;
      case DashboardAction::kAbort:
        running->session->request_abort();
        running->link->abort();
        break;
      case DashboardAction::kStartForParticipant:
        running->session->post_event("experimenter_start",
                                     nlohmann::json({{"screen", view.waiting_for}}).dump());
        running->link->participant_ready();
        break;
      case DashboardAction::kSubmitForParticipant:
        running->session->post_event("experimenter_questionnaire",
                                     nlohmann::json({{"phase", view.gate_phase}}).dump());
        submit_questionnaire();
        break;
      case DashboardAction::kNone:
        break;
    }
    if (dash.text_scale_picked > 0)
      change_text_scale(*running, dash.text_scale_picked, "dashboard");
    dash.text_scale_picked = 0;
    if (dash.screen_move_picked >= 0)
      move_participant_to = running->monitors[dash.screen_move_picked];
    dash.screen_move_picked = -1;
  };
  // The participant's window moved by the experimenter to a lit monitor, between frames. The
  // dashboard's own window there would be under it: the dashboard then goes over the task (F2
  // hides it, F3 gives it its window again).
  const auto move_participant_screen = [&](const SDL_Rect& m) {
    const bool onto_dashboard = on_dashboards_monitor(m);
    window.move_to_monitor(m);
    if (onto_dashboard) own_dashboard_window(false);
    spdlog::info("the participant's screen was moved to the monitor at {},{} ({}x{}){}", m.x, m.y,
                 m.w, m.h,
                 onto_dashboard ? ", the dashboard's: the dashboard is over the task" : "");
    running->session->post_event(
        "screen_moved",
        nlohmann::json({{"monitor", {m.x, m.y, m.w, m.h}}, {"dashboard_over_task", onto_dashboard}})
            .dump());
    running->display_checked_at = -1;  // asked again at once
  };
  const auto show_dashboard = [&](bool on) {
    dash.visible = on;
    if (dash_window) dash_window->show(on);
  };

  while (open) {
    bool space_pressed = false, enter_pressed = false, move_dashboard = false;
    bool closed_by_hand = false, quit = false;
    std::vector<GuiWindow*> windows = {&window};
    if (dash_window) windows.push_back(dash_window.get());
    open = poll_events(windows, [&](const SDL_Event& e) {
      if (e.type == SDL_QUIT) quit = true;
      if (e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_CLOSE &&
          e.window.windowID == window.id())
        closed_by_hand = true;
      if (dash_window && e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_CLOSE &&
          e.window.windowID == dash_window->id())
        show_dashboard(false);  // F2 brings it back
      if (e.type == SDL_DISPLAYEVENT) form.displays = display_names(window.sdl());  // plugged in
      if (e.type != SDL_KEYDOWN || e.key.repeat) return;
      // F2, F3 and Enter (the end of the calibration) are the experimenter's, in either window.
      if (e.key.keysym.sym == SDLK_F2) show_dashboard(!dash.visible);
      if (e.key.keysym.sym == SDLK_F3) move_dashboard = true;
      if (dash.typing_note) return;  // the keys are the note's
      if (e.key.keysym.sym == SDLK_RETURN || e.key.keysym.sym == SDLK_KP_ENTER)
        enter_pressed = true;
      if (e.key.windowID != window.id()) return;  // the rest are the participant's screen's
      if (e.key.keysym.sym == SDLK_SPACE) space_pressed = true;
      if (e.key.keysym.sym == SDLK_F11) window.set_fullscreen(!window.fullscreen());
      if (e.key.keysym.sym == SDLK_ESCAPE && window.fullscreen()) window.set_fullscreen(false);
    });
    // The participant's window closed by hand (its close button, Alt+F4) while a session runs:
    // ask first, since closing stops the session. A signal (SDL_QUIT) closes at once.
    if (!open && closed_by_hand && !quit && running && ended_at < 0) {
      open = true;
      ask_to_close = true;
      // The session waits meanwhile: the pointer is on the question, not on the task.
      if (!running->session->paused()) running->session->set_paused(true, PausedBy::kWindowClose);
    }
    if (move_dashboard) own_dashboard_window(!dash_window);
    if (move_participant_to && running) move_participant_screen(*move_participant_to);
    move_participant_to.reset();
    std::optional<LiveView> dash_view;  // what the dashboard's own window shows this frame
    const bool new_texts = running && texts_checked != running.get();
    if (new_texts) {
      const nlohmann::json texts = running->session->setup().config.texts.to_json();
      for (const auto& [key, text] : texts.items()) window.add_glyphs(text.get<std::string>());
      window.add_glyphs(running->path);  // the stopped screen names the recording
    }
    if (running) window.set_text_scale(static_cast<float>(running->text_scale));
    window.begin_frame();
    if (new_texts) {  // the fonts hold the texts' characters now, as far as they have them
      const ParticipantTexts& texts = running->session->setup().config.texts;
      warn_of_text_problems(find_text_problems(texts, *window.fonts().large));
      for (const std::string& key : texts.untranslated())
        spdlog::warn("participant text '{}' is not translated: it is shown in English", key);
      texts_checked = running.get();
    }
    std::string screen = "setup";
    if (!running) {
      if (seconds() > displays_listed_at + 1) {
        form.displays = display_names(window.sdl());
        displays_listed_at = seconds();
      }
      const SetupChoice choice = draw_setup(form, window.fonts(), seconds());
      if (form.display != placed_on) {
        placed_on = form.display;
        window.move_to_display(placed_on);
        if (dash_window) dash_window->move_to_display(display_beside(placed_on));
      }
      try {
        if (choice.start) running = start_new(form, o);
        if (!choice.resume_path.empty()) running = start_resume(choice.resume_path, o);
        form.message.clear();
      } catch (const std::exception& e) {
        form.message =
            e.what();  // the recording could not be made: say why, stay on the setup screen
        running.reset();
      }
    } else {
      const LiveView view = running->link->snapshot();
      if (const UdpStateStream* out = running->state_out.get()) {
        dash.output_status =
            fmt::format("Session out: UDP {}, {} datagrams sent", out->address(), out->sent());
        if (out->failed())
          dash.output_status += fmt::format(", {} refused by the network", out->failed());
        dash.output_warning = out->failed() > 0;
      }
      watch_display(*running, view, window, seconds());
      WebcamInput* webcam = running->webcam.get();
      if (webcam) {
        webcam->poll(*running->session);  // a failed camera pauses the session
      } else if (running->udp) {
        watch_stream(*running, view, dash);
      } else if (running->feed && running->device == "keyboard") {
        // The letters of a note being typed are not the participant's: the command rests.
        running->feed->set(dash.typing_note ? Eigen::VectorXd(Eigen::VectorXd::Zero(4))
                                            : keyboard_command());
      } else if (running->feed) {
        if (const std::optional<Eigen::VectorXd> command = mouse_command(window))
          running->feed->set(*command);
      }
      const std::string order = running->session->setup().phase_order;
      const std::string task = running->session->setup().config.task;
      const ParticipantTexts& texts = running->session->setup().config.texts;
      screen = screen_of(view);
      if (webcam && webcam->calibrating() && screen == "instructions") screen = "calibration";
      if (running->session->paused() && (screen == "instructions" || screen == "task" ||
                                         screen == "between_blocks" || screen == "rest"))
        screen = "paused";
      if (screen == "calibration") {
        const vision::HandSnapshot& hand = webcam->snapshot();
        const std::string status = webcam->camera_failed() ? "Camera: " + hand.message
                                   : hand.hand             ? texts("calibration_hand_found")
                                                           : texts("calibration_looking");
        if (draw_calibration(window.fonts(), texts, webcam->preview_texture(),
                             webcam->preview_aspect(), status, enter_pressed) &&
            !webcam->end_calibration(*running->session))
          spdlog::warn("calibration: no hand seen yet, it goes on");
      } else if (screen == "instructions") {
        if (draw_instructions(window.fonts(), texts, task, running->device, view.gate_phase, order,
                              running->session->setup().config.episodes_per_block, !running->feed,
                              space_pressed))
          running->link->participant_ready();
      } else if (screen == "questionnaire") {
        if (questionnaire.phase != view.gate_phase) {
          questionnaire = QuestionnaireForm{};
          questionnaire.phase = view.gate_phase;
        }
        if (view.prefill) {
          questionnaire.likert = view.prefill->likert;
          std::snprintf(questionnaire.strategy.data(), questionnaire.strategy.size(), "%s",
                        view.prefill->strategy.c_str());
        }
        if (draw_questionnaire(window.fonts(), texts, questionnaire,
                               texts("questionnaire_title",
                                     {{"part", phase_title(texts, view.gate_phase, order)}}),
                               !running->feed))
          submit_questionnaire();
      } else if (screen == "task") {
        draw_task(window.fonts(), texts, view, order);
        if (webcam) draw_participant_preview(*webcam, window.fonts().small);
      } else if (screen == "between_blocks") {
        draw_between_blocks(window.fonts(), texts, view, seconds());
      } else if (screen == "rest") {
        if (draw_rest(window.fonts(), texts, view, !running->feed, space_pressed))
          running->link->participant_ready();
      } else if (screen == "paused") {
        draw_paused(window.fonts(), texts, running->session->paused_by());
      } else if (screen == "thanks") {
        draw_thank_you(window.fonts(), texts);
      } else {
        draw_stopped(window.fonts(), texts,
                     view.error.empty() ? texts("stopped_by_experimenter") : view.error,
                     running->path);
      }
      if (view.started && view.progress.block != last_block_posted) {
        post_frame_times(*running, window.frames());
        last_block_posted = view.progress.block;
      }
      dash.questionnaire = screen == "questionnaire" ? &questionnaire : nullptr;
      // The screens where the session waits for a person, in the log as they show: when the
      // participant was asked what, beside the blocks' lines.
      if (screen != shown_screen) {
        const std::string of_phase = " of phase " + view.gate_phase;
        const std::string shows = screen == "calibration"     ? "the calibration"
                                  : screen == "instructions"  ? "the instructions" + of_phase
                                  : screen == "questionnaire" ? "the questionnaire" + of_phase
                                  : screen == "rest"          ? "a rest"
                                  : screen == "paused"        ? "the paused screen"
                                                              : "";
        if (!shows.empty()) spdlog::info("the participant's screen shows {}", shows);
      }
      shown_screen = screen;
      watch_session(dash, running->path, running->session->setup().config.task, view, seconds());
      if (dash_window)
        dash_view = view;
      else
        draw_experimenter(view);
      if (view.ended && ended_at < 0) ended_at = seconds();
      if (o.exit_when_done && ended_at >= 0 && seconds() - ended_at > 1.0) open = false;
    }
    if (!o.screenshot.empty()) {
      const bool on_screen = o.screenshot_screen.empty() || o.screenshot_screen == screen;
      if (screenshot_trigger < 0 && on_screen) screenshot_trigger = window.frame_count();
      // The picture is always of the named screen: one that slow frames let go by before
      // after_frames is waited for when it shows again (a later block's task or pause).
      if (screenshot_trigger >= 0 && on_screen &&
          window.frame_count() - screenshot_trigger + 1 >= o.after_frames) {
        window.request_screenshot(o.screenshot);
        if (dash_window && !o.dashboard_screenshot.empty())
          dash_window->request_screenshot(o.dashboard_screenshot);
        screenshot_taken = true;
        open = false;
      } else if (!on_screen && ended_at >= 0) {
        open = false;  // the session has ended: the screen cannot show again
      }
    }
    if (ask_to_close) {
      ImGui::OpenPopup("Stop the session?");
      ask_to_close = false;
    }
    const CloseAnswer close_answer = draw_close_question();
    if (close_answer == CloseAnswer::kStop) open = false;
    if (close_answer == CloseAnswer::kKeep && running && running->session->paused() &&
        running->session->paused_by() == PausedBy::kWindowClose)
      running->session->set_paused(false, PausedBy::kWindowClose);
    // The strategy answer, written right to left, is being typed in, on the participant's screen
    // or on the dashboard (in the window that has it).
    const bool dashboard_rtl = dash.visible && dash.typing_right_to_left;
    window.mirror_arrow_keys((screen == "questionnaire" && questionnaire.typing_right_to_left) ||
                             (!dash_window && dashboard_rtl));
    if (dash_window) dash_window->mirror_arrow_keys(dashboard_rtl);
    window.present();
    if (dash_window && dash.visible) {
      dash_window->begin_frame();
      if (dash_view)
        draw_experimenter(*dash_view);
      else
        draw_dashboard_before_session();
      dash_window->present();
    }
    window.wait_for_next_frame();
  }
  if (!o.dashboard_screenshot.empty() && screenshot_taken &&
      (!dash_window || dash_window->screenshot_pending() || dash_window->screenshot_failed()))
    throw std::runtime_error("no screenshot written to " + o.dashboard_screenshot +
                             (!dash_window   ? ": the dashboard is not in a window of its own"
                              : dash.visible ? ""
                                             : ": the dashboard's window was closed"));
  if (!o.screenshot.empty() && (!screenshot_taken || window.screenshot_failed())) {
    if (!screenshot_taken && !o.screenshot_screen.empty())
      throw UsageError("no screenshot written to " + o.screenshot + ": the " + o.screenshot_screen +
                       " screen did not show for " + std::to_string(o.after_frames) + " frames");
    throw std::runtime_error("no screenshot written to " + o.screenshot);
  }

  nlohmann::json report = {{"frames", window.frames().summary()}, {"display", window.display()}};
  if (dash_window) report["dashboard_display"] = dash_window->display();
  bool stopped_on_error = false;  // the runner threw (and the error was logged then)
  if (running) {
    running->stop();
    stopped_on_error = !running->link->snapshot().error.empty();
    // The runner has stopped: what it could not record any more goes in through a connection of
    // our own (the frame times since the last block, and those of the whole run).
    Recorder recorder = Recorder::open(running->path);
    const auto& all = window.frames().intervals_ms;
    try {
      if (static_cast<int>(all.size()) > running->frames_posted)
        recorder.add_event(
            "frame_times",
            FrameStats{{all.begin() + running->frames_posted, all.end()}}.summary().dump());
      recorder.add_event("frame_times_session", window.frames().summary().dump());
    } catch (const RecordingWriteError& e) {  // a full disk: the episodes are what matters
      spdlog::warn("the frame times were not recorded: {}", e.what());
    }
    report["recording"] = running->path;
    report["status"] = recorder.session().status;
    report["episodes"] = recorder.episode_count();
  }
  if (o.json) print_report(report, true);
  return stopped_on_error ? 1 : 0;  // for the scripts that run the app
}

}  // namespace mimi
