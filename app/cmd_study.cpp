// mimi study: the desktop app that runs a study with a participant (app/gui/study_app.h).
#include <memory>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/gui/setup_screen.h"
#include "app/gui/study_app.h"
#include "engine/study_config.h"
#include "engine/udp_address.h"

namespace mimi {

Subcommand add_study_command(CLI::App& app) {
  auto o = std::make_shared<StudyAppOptions>();
  auto participant = std::make_shared<int>(0);
  auto seed = std::make_shared<std::uint64_t>(0);
  CLI::App* sub =
      app.add_subcommand("study",
                         "Run a study with a participant: setup screen, task, questionnaires, "
                         "experimenter dashboard (F2)");
  sub->add_option("--config", o->config, "Study config (JSON); default: the task's paper protocol");
  auto* task = sub->add_option("--task", o->task,
                               "cursor or lander (with --config, it must be the config's)")
                   ->check(CLI::IsMember({"cursor", "lander"}));
  sub->add_option("--data-dir", o->data_dir, "Folder of the recordings (default: data)");
  auto* p = sub->add_option("--participant", *participant, "Participant number (even: AB, odd: BA)")
                ->check(CLI::Range(0, 1000000));
  auto* s = sub->add_option("--seed", *seed, "Session seed (default: the participant number)")
                ->check(kUnsigned64);
  sub->add_option("--device", o->device,
                  "Input: mouse (cursor), webcam or keyboard (lander), udp (either), or sim")
      ->check(CLI::IsMember({"mouse", "keyboard", "webcam", "udp", "sim"}));
  sub->add_option("--drive", o->device,
                  "sim: a simulated participant drives the whole flow (same as --device sim)")
      ->check(CLI::IsMember({"sim"}));
  sub->add_option("--camera", o->camera,
                  "Webcam: a camera index (default 0) or a video file to play as the camera");
  sub->add_option("--camera-size", o->camera_size,
                  "Webcam resolution: 640x480 (default), 1280x720 or 320x240")
      ->check(CLI::IsMember({"640x480", "1280x720", "320x240"}));
  sub->add_flag("--save-camera-video", o->save_camera_video,
                "Webcam: keep the camera's frames beside the recording (RECORDING.camera-N.avi)");
  sub->add_flag("--full-models", o->full_models,
                "Webcam: MediaPipe's full hand models instead of the lite ones");
  sub->add_option("--udp-host", o->udp_host,
                  "Udp: the address to listen on (default 127.0.0.1; 0.0.0.0 takes the network)");
  sub->add_option("--udp-port", o->udp_port, "Udp: the port to listen on (default 9870)")
      ->check(CLI::Range(1, 65535));
  sub->add_option("--udp-from", o->udp_from,
                  "Udp: take commands from this sender alone (10.0.0.5, or 10.0.0.5:5005)")
      ->check(CLI::Validator(
          [](std::string& s) {
            return parse_udp_address(s) ? std::string()
                                        : "not an IPv4 address, or address:port (such as "
                                          "10.0.0.5 or 10.0.0.5:5005)";
          },
          "SENDER"));
  sub->add_option("--udp-state-to", o->udp_state_to,
                  "Any device: stream each step and stage as JSON datagrams to this ip:port")
      ->check(CLI::Validator(
          [](std::string& s) {
            const std::optional<UdpAddress> to = parse_udp_address(s);
            return to && to->port ? std::string()
                                  : "not an IPv4 address and port (such as 127.0.0.1:9871)";
          },
          "IP:PORT"));
  sub->add_option("--user", o->user, "Simulated user profile with --drive sim (see mimi sim)");
  sub->add_option("--user-intuitive-angle", o->intuitive_angle,
                  "Cursor: the simulated user's intuitive rotation (rad)")
      ->check(angle_range());
  sub->add_flag("--start", o->start, "Skip the setup screen and start with these options");
  auto* resume = sub->add_option(
      "--resume", o->resume,
      "Resume this unfinished recording at once, with the settings it was started with");
  // Those settings are the recording's: a flag that would set them is refused, not ignored.
  for (const char* flag :
       {"--config", "--task", "--data-dir", "--participant", "--seed", "--device", "--drive",
        "--camera", "--camera-size", "--save-camera-video", "--full-models", "--udp-host",
        "--udp-port", "--udp-from", "--user", "--user-intuitive-angle", "--start"})
    sub->get_option(flag)->excludes(resume);
  auto* screenshot =
      sub->add_option("--screenshot", o->screenshot, "Write a PNG of the window and exit");
  sub->add_option("--after-frames", o->after_frames, "Frames after the screen shows (default 30)")
      ->check(CLI::Range(1, 1000000))
      ->needs(screenshot);
  sub->add_option("--screenshot-screen", o->screenshot_screen,
                  "The screen to capture (default: the first); --drive sim waits at its gate")
      ->check(CLI::IsMember({"setup", "calibration", "instructions", "task", "between_blocks",
                             "questionnaire", "rest", "paused", "thanks", "stopped"}))
      ->needs(screenshot);
  sub->add_flag("--dashboard", o->dashboard, "Open the experimenter dashboard at once");
  sub->add_flag("--dashboard-window", o->dashboard_window,
                "The dashboard in a window of its own (on another display when there is one): "
                "the participant's screen shows none of it");
  sub->add_option("--dashboard-screenshot", o->dashboard_screenshot,
                  "With --dashboard-window and --screenshot: a PNG of the dashboard's window too");
  sub->add_flag("--fullscreen", o->fullscreen, "Start fullscreen (F11 toggles)");
  sub->add_option("--display", o->display,
                  "The participant's display, numbered from 0 (default 0): the window opens, and "
                  "goes fullscreen, there")
      ->check(CLI::Range(0, 63));
  sub->add_option("--text-scale", o->text_scale,
                  "The participant screens' text at this many times its usual size, 0.5 to 3 "
                  "(default: the config's text_scale, 1; with --resume, the size the session had "
                  "last)")
      ->check(finite_range(kMinTextScale, kMaxTextScale));
  sub->add_flag("--exit-when-done", o->exit_when_done,
                "Close the window once the session has ended");
  sub->add_option("--width", o->width, "Window width (default 1280)")->check(CLI::Range(640, 8192));
  sub->add_option("--height", o->height, "Window height (default 800)")
      ->check(CLI::Range(480, 8192));
  sub->add_flag("--json", o->json, "Print a JSON report at exit");
  // A device's own flags, refused once the session's device is known to be another (--device, or
  // --start with the task's first device): they were ignored. Without either they fill in the
  // setup screen, where the experimenter may still pick that device.
  const auto check_device_flags = [sub, o](const std::string& session_task) {
    if (o->device.empty() && !o->start) return;
    const std::string device = o->device.empty() ? devices_for(session_task).front() : o->device;
    for (const auto& [flag, wants] : std::initializer_list<std::pair<const char*, const char*>>{
             {"--camera", "webcam"},
             {"--camera-size", "webcam"},
             {"--save-camera-video", "webcam"},
             {"--full-models", "webcam"},
             {"--udp-host", "udp"},
             {"--udp-port", "udp"},
             {"--udp-from", "udp"},
             {"--user", "sim"},
             {"--user-intuitive-angle", "sim"}})
      if (sub->get_option(flag)->count() && device != wants)
        throw UsageError(std::string(flag) + " is for --device " + wants +
                         ", and this session's device is " + device);
  };
  return {sub, [o, participant, seed, p, s, task, check_device_flags] {
            // As mimi sim: a config without "task" is for the cursor, and says so.
            const std::string session_task =
                o->config.empty() ? o->task : load_study_config(o->config).task;
            if (task->count() && session_task != o->task)
              throw UsageError("--task " + o->task + " disagrees with the task of " + o->config +
                               " (" + session_task + ")");
            check_device_flags(session_task);
            if (p->count()) o->participant = *participant;
            if (s->count()) o->seed = *seed;
            try {
              return run_study_app(*o);
            } catch (const std::runtime_error& e) {
              if (dynamic_cast<const UsageError*>(&e)) throw;
              throw UsageError(e.what());
            }
          }};
}

}  // namespace mimi
