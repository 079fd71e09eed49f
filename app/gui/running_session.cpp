#include "app/gui/running_session.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "engine/study_folder.h"

namespace mimi {

namespace {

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

}  // namespace

void change_text_scale(RunningSession& r, double scale, const std::string& by) {
  if (scale == r.text_scale) return;
  spdlog::info("the participant's text size is now {} (was {}), set by the {}", percent_text(scale),
               percent_text(r.text_scale), by);
  r.session->post_event(
      "text_scale", nlohmann::json({{"scale", scale}, {"was", r.text_scale}, {"by", by}}).dump());
  r.text_scale = scale;
}

std::unique_ptr<RunningSession> start_new_session(const SetupForm& form, const StudyAppOptions& o) {
  auto r = std::make_unique<RunningSession>();
  if (form.participant_id() < 0)  // the setup screen keeps Start disabled; this is for --start
    throw UsageError("participant " + std::to_string(form.participant) +
                     ": must be between 0 and 1000000");
  if (form.seed < -1)
    throw UsageError("seed " + std::to_string(form.seed) + ": must be -1 or more");
  SessionSetup setup;
  setup.config = form_config(form);
  leave_a_core_for_the_display(setup.config);
  setup.participant = form.participant_id();
  setup.phase_order = form_order(form, setup.config);
  setup.seed = form.seed >= 0 ? static_cast<std::uint64_t>(form.seed)
                              : static_cast<std::uint64_t>(setup.participant);
  const std::string dir = text_of(form.data_dir);
  if (const std::string why = data_folder_problem(dir); !why.empty())
    throw UsageError("data folder (--data-dir) " + dir + ": " + why);
  std::error_code ec;
  if (!std::filesystem::create_directory(dir, ec) && ec)  // false without ec: it is there
    throw UsageError("data folder (--data-dir) " + dir +
                     ": cannot make the folder: " + ec.message());
  r->path = new_recording_path(dir, setup.participant, form.task, timestamp());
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

std::unique_ptr<RunningSession> resume_session(const std::string& path, const StudyAppOptions& o) {
  auto r = std::make_unique<RunningSession>();
  r->path = path;
  const SessionRecord s = Recorder::open_to_read(path).session();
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

}  // namespace mimi
