#include "app/gui/study_app.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "app/cli_util.h"
#include "app/gui/dashboard.h"
#include "app/gui/display_watch.h"
#include "app/gui/gui_window.h"
#include "app/gui/participant_screens.h"
#include "app/gui/running_session.h"
#include "app/gui/session_link.h"
#include "app/gui/session_watch.h"
#include "app/gui/setup_screen.h"
#include "app/gui/soft_wrap.h"
#include "app/gui/text_check.h"
#include "app/gui/webcam_input.h"
#include "engine/session_notes.h"
#include "engine/study_folder.h"
#include "engine/study_session.h"

namespace mimi {

namespace {
using Clock = std::chrono::steady_clock;

enum class CloseAnswer { kNone, kStop, kKeep };

// Asked when the participant's window is closed by hand during a session. kStop: close (the
// session stops as an abort does; it can be resumed).
// The session waits while a question whether to stop it shows (the close question, the
// dashboard's Abort): the pointer is on the question, not on the task. Answered Keep running, it
// goes on, unless something else has paused it meanwhile.
void pause_while_asking(StudySession& session, PausedBy question) {
  if (!session.paused()) session.set_paused(true, question);
}
void resume_after_asking(StudySession& session, PausedBy question) {
  if (session.paused() && session.paused_by() == question) session.set_paused(false, question);
}

CloseAnswer draw_close_question() {
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(600.0f, ImGui::GetIO().DisplaySize.x - 40), 0));
  if (!ImGui::BeginPopupModal("Stop the session?", nullptr, ImGuiWindowFlags_AlwaysAutoResize))
    return CloseAnswer::kNone;
  ImGui::TextWrapped(
      "A session is running, and closing this window stops it. The episode in progress is "
      "dropped; every finished episode stays recorded, and the session can be resumed from the "
      "setup screen.");
  CloseAnswer answer = CloseAnswer::kNone;
  if (ImGui::Button("Stop the session and close", ImVec2(260, 0))) answer = CloseAnswer::kStop;
  ImGui::SameLine();
  if (ImGui::Button("Keep running", ImVec2(160, 0)) ||
      ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape)))
    answer = CloseAnswer::kKeep;
  if (answer != CloseAnswer::kNone) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
  return answer;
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
}  // namespace

int run_study_app(const StudyAppOptions& o) {
  if (o.task != "cursor" && o.task != "lander") throw UsageError("--task must be cursor or lander");
  SetupForm form;
  form.task = o.task;
  form.participant = o.participant.value_or(0);
  if (o.seed && *o.seed > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()))
    throw UsageError("--seed " + std::to_string(*o.seed) + ": the study app takes seeds up to " +
                     std::to_string(std::numeric_limits<long long>::max()));
  form.seed = o.seed ? static_cast<long long>(*o.seed) : -1;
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
  // Checked before a session starts: a screenshot that cannot be written would end it at once.
  if (!o.screenshot.empty()) require_screenshot_path("--screenshot", o.screenshot);
  if (!o.dashboard_screenshot.empty())
    require_screenshot_path("--dashboard-screenshot", o.dashboard_screenshot);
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
  // The keys go back to the participant's window when the dashboard's, which has them since a
  // click there, closes or hides: with no window manager, no window would have them.
  const auto keys_back_from_dashboard = [&] {
    if (dash_window && dash_window->has_keyboard()) SDL_SetWindowInputFocus(window.sdl());
  };
  // The notes' characters are drawn as what is typed is (a note that `mimi note` added before a
  // resume, or one typed before the dashboard had a window of its own, showed as "?").
  std::size_t notes_in_fonts = 0, notes_in_dash_fonts = 0;
  const auto add_note_glyphs = [&](GuiWindow& w, std::size_t& done) {
    if (!running || !running->notes) return;
    const std::vector<NoteWriter::Entry> entries = running->notes->entries();
    for (; done < entries.size(); ++done) w.add_glyphs(entries[done].note.text);
  };
  const auto own_dashboard_window = [&](bool on) {
    notes_in_dash_fonts = 0;
    if (!on) keys_back_from_dashboard();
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
    running = resume_session(o.resume, o);
  else if (o.start || form.device == "sim")
    running = start_new_session(form, o);
  spdlog::info("{}", window.description());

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
    answers.strategy = without_soft_wraps(questionnaire.strategy.data());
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
        : webcam && webcam->waiting_for_first_frame()
            ? "The camera is starting again: the session goes on at its first frame."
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
      case DashboardAction::kAbortAsked:
        pause_while_asking(*running->session, PausedBy::kAbortQuestion);
        break;
      case DashboardAction::kAbortDeclined:
        resume_after_asking(*running->session, PausedBy::kAbortQuestion);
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
    if (!on) keys_back_from_dashboard();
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
      // F2 and F3 are the experimenter's, in either window.
      if (e.key.keysym.sym == SDLK_F2) show_dashboard(!dash.visible);
      if (e.key.keysym.sym == SDLK_F3) move_dashboard = true;
      if (dash.typing_note) return;  // the keys are the note's
      // Space and Enter count in either window while no field there takes text: after a click on
      // the dashboard's window that window has the one keyboard, and the participant must still
      // be able to start a phase.
      const bool in_dashboard = dash_window && e.key.windowID == dash_window->id();
      if (e.key.windowID == window.id() || (in_dashboard && !dash_window->wants_text())) {
        if (e.key.keysym.sym == SDLK_SPACE) space_pressed = true;
        if (e.key.keysym.sym == SDLK_RETURN || e.key.keysym.sym == SDLK_KP_ENTER)
          enter_pressed = true;
      }
      if (e.key.windowID != window.id()) return;  // the rest are the participant's screen's
      if (e.key.keysym.sym == SDLK_F11) window.set_fullscreen(!window.fullscreen());
      // Escape in the strategy box leaves the box, not the fullscreen the participant sits in.
      if (e.key.keysym.sym == SDLK_ESCAPE && window.fullscreen() && !window.wants_text())
        window.set_fullscreen(false);
    });
    // A signal (SDL_QUIT) closes at once; it is said, since nobody at the screen asked for it.
    if (quit && running && ended_at < 0) {
      spdlog::warn(
          "asked to quit (a signal such as SIGTERM, or the desktop logging out): the session "
          "stops here, with every finished episode recorded");
      running->session->post_event("quit", "a signal or the desktop asked the app to quit");
    }
    // The participant's window closed by hand (its close button, Alt+F4) while a session runs:
    // ask first, since closing stops the session.
    if (!open && closed_by_hand && !quit && running && ended_at < 0) {
      open = true;
      ask_to_close = true;
      pause_while_asking(*running->session, PausedBy::kWindowClose);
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
      notes_in_fonts = notes_in_dash_fonts = 0;
    }
    add_note_glyphs(window, notes_in_fonts);
    if (dash_window) add_note_glyphs(*dash_window, notes_in_dash_fonts);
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
      // The recording could not be made or resumed (no camera, a port in use): say why, and stay
      // on the setup screen with it until the next try.
      try {
        if (choice.start || !choice.resume_path.empty()) form.message.clear();
        if (choice.start) running = start_new_session(form, o);
        if (!choice.resume_path.empty()) running = resume_session(choice.resume_path, o);
      } catch (const std::exception& e) {
        form.message = e.what();
        spdlog::warn("the session could not be {}: {}", choice.start ? "started" : "resumed",
                     e.what());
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
        // A failed camera pauses the session; once it has ended, a camera (or video) that stops
        // means nothing.
        if (!view.ended) webcam->poll(*running->session);
      } else if (running->udp) {
        if (!view.ended) watch_stream(*running, view, dash);  // then it keeps the last word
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
      dash.calibrating = screen == "calibration";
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
      watch_session(dash, running->path, running->session->setup().config.task, view,
                    running->session->paused(), seconds());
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
    if (close_answer == CloseAnswer::kKeep && running)
      resume_after_asking(*running->session, PausedBy::kWindowClose);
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
    report["recording"] = running->path;
    // A recording moved away, or taken by another session, while this one ran gets no more.
    if (const std::string lost = running->session->recording_lost(); !lost.empty()) {
      spdlog::warn("the frame times were not recorded: {}", lost);
      report["status"] = "interrupted";
    } else {
      // The runner has stopped: what it could not record any more goes in through a connection
      // of our own (the frame times since the last block, and those of the whole run).
      Recorder recorder = Recorder::open(running->path);
      const auto& all = window.frames().intervals_ms;
      try {
        if (static_cast<int>(all.size()) > running->frames_posted)
          recorder.add_event("frame_times",
                             window.frames().since(running->frames_posted).summary().dump());
        recorder.add_event("frame_times_session", window.frames().summary().dump());
      } catch (const RecordingWriteError& e) {  // a full disk: the episodes are what matters
        spdlog::warn("the frame times were not recorded: {}", e.what());
      }
      // The runner has stopped: a session still "running" in its file stopped before its end.
      const std::string status = recorder.session().status;
      report["status"] = status == "running" ? "interrupted" : status;
      report["episodes"] = recorder.episode_count();
    }
  }
  if (o.json) print_report(report, true);
  return stopped_on_error ? 1 : 0;  // for the scripts that run the app
}

}  // namespace mimi
