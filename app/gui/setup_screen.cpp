#include "app/gui/setup_screen.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <map>

#include "app/cli_util.h"
#include "app/session_files.h"
#include "engine/udp_address.h"

namespace mimi {

namespace {
const char* kOrders[] = {"participant", "AB", "BA"};

std::string device_label(const std::string& device) {
  if (device == "mouse") return "Mouse (direction from the window centre)";
  if (device == "keyboard") return "Keyboard (A/D, S/W, J/L, K/I)";
  if (device == "webcam") return "Webcam (hand gestures: thumb-to-fingertip distances)";
  if (device == "udp") return "Network stream (UDP: commands sent by another program)";
  return "Simulated user (no person needed)";
}

// The row label in a fixed first column, so the fields line up.
void label(const char* text) {
  ImGui::AlignTextToFramePadding();
  ImGui::TextUnformatted(text);
  ImGui::SameLine(220);
  ImGui::SetNextItemWidth(-1);
}

// Rescans the data folder every two seconds (another session may have ended), and at once when
// the form names another folder; the scan runs on its own thread, so the window never waits.
void refresh_folder(SetupForm& form, double now) {
  const std::string dir = text_of(form.data_dir);
  if (form.scanning.valid() &&
      form.scanning.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    StudyFolder scanned = form.scanning.get();
    if (scanned.dir == dir) form.folder = std::move(scanned), form.folder_ready = true;
  }
  if (form.folder.dir != dir) {
    form.folder = StudyFolder();
    form.folder.dir = dir;
    form.folder_ready = false;
    form.scanned_at = -1e9;
  }
  if (form.scanning.valid() || now - form.scanned_at < 2.0) return;
  form.scanning = std::async(std::launch::async, [dir, previous = form.folder] {
    return scan_study_folder(dir, &previous);
  });
  form.space_warning =
      low_space_warning(dir, form.task, form.device == "webcam" && form.save_camera_video);
  form.scanned_at = now;
}

// "finished, 360 of 360 episodes, started 2026-12-16T10:03:00Z"
std::string session_text(const FolderSession& s) {
  std::string out = s.state + ", " + std::to_string(s.summary.episodes);
  if (s.episodes_planned > 0) out += " of " + std::to_string(s.episodes_planned);
  return out + " episodes, started " + s.started_at;
}

// The participant's earlier sessions of the task: a warning, and the box that lets a new one start.
// Returns whether a new session may start.
bool earlier_sessions_of_participant(SetupForm& form) {
  const std::vector<FolderSession> earlier =
      sessions_of(form.folder, form.task, form.participant_id());
  const std::string key =
      text_of(form.data_dir) + "|" + form.task + "|" + std::to_string(form.participant);
  if (form.run_again_for != key) form.run_again = false, form.run_again_for = key;
  if (earlier.empty()) return true;
  ImGui::PushStyleColor(ImGuiCol_Text, gui_colors::kWarn);
  ImGui::PushTextWrapPos(0);
  ImGui::Text(
      "Participant %lld already has %s of this task in the data folder (the newest: %s).%s",
      form.participant,
      earlier.size() == 1 ? "a session" : fmt::format("{} sessions", earlier.size()).c_str(),
      session_text(earlier.front()).c_str(),
      earlier.front().unfinished() && earlier.front().state != "running"
          ? " To continue it, use Resume below."
          : "");
  ImGui::PopTextWrapPos();
  ImGui::PopStyleColor();
  const std::string box =
      fmt::format("Record a new session for participant {} all the same", form.participant);
  ImGui::Checkbox(box.c_str(), &form.run_again);
  return form.run_again;
}

// The folder's sessions of the task at a glance: how the finished ones balance the orders.
void folder_summary(const SetupForm& form) {
  if (!form.folder_ready) {
    ImGui::TextColored(ImColor(gui_colors::kMuted), "This folder: reading its recordings...");
    return;
  }
  int of_task = 0;
  for (const FolderSession& s : form.folder.sessions) of_task += s.task == form.task;
  const std::map<std::string, int> orders = finished_orders(form.folder, form.task);
  ImGui::TextColored(ImColor(gui_colors::kMuted),
                     "This folder: %d %s session%s, %d finished (AB %d, BA %d).", of_task,
                     form.task.c_str(), of_task == 1 ? "" : "s", orders.at("AB") + orders.at("BA"),
                     orders.at("AB"), orders.at("BA"));
  const TaskResults results = finished_results(form.folder, form.task);
  if (results.sessions > 0)
    ImGui::TextColored(
        ImColor(gui_colors::kMuted),
        "Their means: true reward %s in phase A and %s in phase B's last 50 "
        "episodes; rho(MI, reward) %s.",
        fixed(results.a_true_reward, 3).c_str(), fixed(results.b_last50_true_reward, 3).c_str(),
        std::isfinite(results.spearman_mi_true) ? fixed(results.spearman_mi_true, 3).c_str()
                                                : "undefined");
  ImGui::PushStyleColor(ImGuiCol_Text, gui_colors::kWarn);
  ImGui::PushTextWrapPos(0);
  for (const UnreadableRecording& u : form.folder.unreadable)
    ImGui::Text("Not a readable recording: %s", u.error.c_str());
  ImGui::PopTextWrapPos();
  ImGui::PopStyleColor();
}
}  // namespace

std::vector<std::string> devices_for(const std::string& task) {
  if (task == "lander") return {"webcam", "keyboard", "udp", "sim"};
  return {"mouse", "udp", "sim"};
}

StudyConfig form_file_config(const SetupForm& form) {
  const std::string path = text_of(form.config_path);
  StudyConfig config = path.empty() ? default_study_config(form.task) : load_study_config(path);
  if (config.task != form.task)
    throw std::invalid_argument("the config " + path + " is for the " + config.task +
                                " task, not " + form.task);
  return config;
}

StudyConfig form_config(const SetupForm& form) {
  StudyConfig config = form_file_config(form);
  if (form.text_scale > 0) config.text_scale = form.text_scale;
  return config;
}

std::string form_order(const SetupForm& form, const StudyConfig& config) {
  return form.order == "participant" ? phase_order(config, form.participant_id()) : form.order;
}

SetupChoice draw_setup(SetupForm& form, const GuiFonts& fonts, double now) {
  SetupChoice choice;
  refresh_folder(form, now);
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->Pos);
  ImGui::SetNextWindowSize(viewport->Size);
  // It scrolls: a folder's warnings and unfinished sessions can take more than a small window.
  ImGui::Begin("##setup", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoCollapse);
  const float width = std::min(980.0f, viewport->Size.x - 60);
  ImGui::SetCursorPosX((viewport->Size.x - width) / 2);
  ImGui::BeginGroup();
  ImGui::PushFont(fonts.large);
  ImGui::TextUnformatted("MIMI Studio: new session");
  ImGui::PopFont();
  ImGui::PushStyleColor(ImGuiCol_Text, gui_colors::kMuted);
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + width);
  ImGui::TextUnformatted(
      "Set up the session, then press Start. F2 shows the experimenter dashboard, F3 moves it to "
      "a window of its own and back, F11 toggles fullscreen.");
  ImGui::PopTextWrapPos();
  ImGui::PopStyleColor();
  ImGui::Dummy(ImVec2(0, 8));
  const bool choose_display = form.displays.size() > 1;
  const bool seen_before = !sessions_of(form.folder, form.task, form.participant_id()).empty();
  ImGui::BeginChild("##fields",
                    ImVec2(width, (form.device == "webcam" || form.device == "udp" ? 450 : 370) +
                                      (choose_display ? 40 : 0) + (seen_before ? 95 : 0)),
                    true);
  ImGui::PushItemWidth(-1);
  label("Participant ID");
  const int next_free = next_free_participant(form.folder, form.task);
  if (next_free > 0) ImGui::SetNextItemWidth(200);
  constexpr long long kStep = 1, kFastStep = 100;
  ImGui::InputScalar("##participant", ImGuiDataType_S64, &form.participant, &kStep, &kFastStep);
  if (next_free > 0) {
    ImGui::SameLine();
    if (ImGui::Button(fmt::format("Next unused: {}", next_free).c_str()))
      form.participant = next_free;
  }
  const bool may_start_participant = earlier_sessions_of_participant(form);
  label("Task");
  if (ImGui::BeginCombo("##task", form.task == "cursor" ? "Cursor (2-D, rotation interface)"
                                                        : "Lunar Lander (linear interface)")) {
    for (const char* t : {"cursor", "lander"}) {
      if (ImGui::Selectable(std::strcmp(t, "cursor") == 0 ? "Cursor (2-D, rotation interface)"
                                                          : "Lunar Lander (linear interface)",
                            form.task == t)) {
        form.task = t;
        form.device = devices_for(t).front();
        form.config_path.fill(0);
      }
    }
    ImGui::EndCombo();
  }
  label("Input device");
  if (ImGui::BeginCombo("##device", device_label(form.device).c_str())) {
    for (const std::string& d : devices_for(form.task))
      if (ImGui::Selectable(device_label(d).c_str(), form.device == d)) form.device = d;
    ImGui::EndCombo();
  }
  if (form.device == "webcam") {
    label("Camera");
    ImGui::InputTextWithHint("##camera", "a camera index (0, 1, ...) or a video file",
                             form.camera.data(), form.camera.size());
    label("Resolution, models");
    char size[32];
    std::snprintf(size, sizeof size, "%dx%d", kCameraSizes[form.camera_size][0],
                  kCameraSizes[form.camera_size][1]);
    ImGui::SetNextItemWidth(200);
    if (ImGui::BeginCombo("##camera_size", size)) {
      for (int i = 0; i < static_cast<int>(std::size(kCameraSizes)); ++i) {
        std::snprintf(size, sizeof size, "%dx%d", kCameraSizes[i][0], kCameraSizes[i][1]);
        if (ImGui::Selectable(size, form.camera_size == i)) form.camera_size = i;
      }
      ImGui::EndCombo();
    }
    ImGui::SameLine();
    ImGui::Checkbox("full models (slower, steadier)", &form.full_models);
    ImGui::SameLine();
    ImGui::Checkbox("keep camera video", &form.save_camera_video);
  }
  if (form.device == "udp") {
    label("Listen on");
    ImGui::SetNextItemWidth(200);
    ImGui::InputText("##udp_host", form.udp_host.data(), form.udp_host.size());
    ImGui::SameLine();
    ImGui::TextUnformatted("port");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(160);
    ImGui::InputInt("##udp_port", &form.udp_port);
    ImGui::SameLine();
    ImGui::TextColored(ImColor(gui_colors::kMuted), "%s",
                       form.task == "cursor" ? "a datagram a command: \"0.3 -0.8\""
                                             : "a datagram a command: \"0.3 -0.8 0 1\"");
    label("Only from");
    ImGui::SetNextItemWidth(200);
    ImGui::InputTextWithHint("##udp_from", "any sender", form.udp_from.data(),
                             form.udp_from.size());
    ImGui::SameLine();
    ImGui::TextColored(ImColor(gui_colors::kMuted),
                       "the decoder's address (or address:port); empty: any");
  }
  // The order: filled in from the participant number, can be overridden.
  std::string config_error;
  StudyConfig config;
  try {
    config = form_file_config(form);
  } catch (const std::exception& e) {
    config_error = e.what();
  }
  const std::string from_participant =
      config_error.empty() && form.participant_id() >= 0
          ? "From participant number: " + phase_order(config, form.participant_id())
          : "From participant number";
  label("A/B order");
  if (ImGui::BeginCombo(
          "##order", form.order == "participant" ? from_participant.c_str() : form.order.c_str())) {
    for (const char* o : kOrders)
      if (ImGui::Selectable(std::strcmp(o, "participant") == 0 ? from_participant.c_str() : o,
                            form.order == o))
        form.order = o;
    ImGui::EndCombo();
  }
  if (choose_display) {
    label("Participant's display");
    const int shown = std::clamp(form.display, 0, static_cast<int>(form.displays.size()) - 1);
    if (ImGui::BeginCombo("##display", form.displays[shown].c_str())) {
      for (int d = 0; d < static_cast<int>(form.displays.size()); ++d)
        if (ImGui::Selectable(form.displays[d].c_str(), form.display == d)) form.display = d;
      ImGui::EndCombo();
    }
  }
  label("Participant's text size");
  {
    const std::string from_config = "From the study config: " + percent_text(config.text_scale);
    if (ImGui::BeginCombo(
            "##text_scale",
            form.text_scale > 0 ? percent_text(form.text_scale).c_str() : from_config.c_str(),
            ImGuiComboFlags_HeightLarge)) {  // every size shows: no scrolling
      if (ImGui::Selectable(from_config.c_str(), form.text_scale <= 0)) form.text_scale = 0;
      for (const double scale : kTextScales)
        if (ImGui::Selectable(percent_text(scale).c_str(), form.text_scale == scale))
          form.text_scale = scale;
      ImGui::EndCombo();
    }
  }
  label("Study config");
  ImGui::InputTextWithHint(
      "##config", form.task == "cursor" ? "the paper's cursor study" : "the paper's lander study",
      form.config_path.data(), form.config_path.size());
  label("Data folder");
  ImGui::InputText("##data", form.data_dir.data(), form.data_dir.size());
  label("Seed");
  ImGui::InputScalar("##seed", ImGuiDataType_S64, &form.seed, &kStep, &kFastStep);
  ImGui::SameLine();
  ImGui::PopItemWidth();
  ImGui::NewLine();
  ImGui::TextColored(ImColor(gui_colors::kMuted), "Seed -1 uses the participant number.");
  ImGui::EndChild();

  // Validation, in the window.
  std::string problem = config_error;
  if (problem.empty() && form.participant_id() < 0)
    problem = "The participant ID must be between 0 and 1000000.";
  if (problem.empty() && text_of(form.data_dir).empty())
    problem = "Choose a data folder for the recording.";
  if (problem.empty() && !form.folder_ready) problem = "Reading the data folder's recordings...";
  if (problem.empty() && !form.folder.unusable.empty())
    problem = "Data folder: " + form.folder.unusable + ".";
  if (problem.empty() && !may_start_participant)
    problem = "Participant " + std::to_string(form.participant) +
              " has been recorded on this task before: tick the box under the ID, or change it.";
  if (problem.empty() && form.seed < -1) problem = "The seed must be -1 or a non-negative number.";
  if (problem.empty() && form.device == "webcam" && text_of(form.camera).empty())
    problem = "Name the camera: an index such as 0, or a video file.";
  if (problem.empty() && form.device == "udp" && (form.udp_port < 1 || form.udp_port > 65535))
    problem = "The UDP port must be between 1 and 65535.";
  if (problem.empty() && form.device == "udp" && !text_of(form.udp_from).empty() &&
      !parse_udp_address(text_of(form.udp_from)))
    problem = "Only from: an IPv4 address, or address:port (such as 10.0.0.5 or 10.0.0.5:5005).";
  ImGui::Dummy(ImVec2(0, 6));
  if (!problem.empty()) ImGui::TextColored(ImColor(gui_colors::kWarn), "%s", problem.c_str());
  if (!form.message.empty())
    ImGui::TextColored(ImColor(gui_colors::kWarn), "%s", form.message.c_str());
  // A warning, not a problem: the session may still fit, and a full disk loses nothing recorded.
  if (!form.space_warning.empty())
    ImGui::TextColored(ImColor(gui_colors::kWarn), "Disk nearly full: %s.",
                       form.space_warning.c_str());
  if (problem.empty() && form.message.empty())
    ImGui::TextColored(ImColor(gui_colors::kGood), "Ready: %d practice episode%s, then phases %s.",
                       config.practice_episodes, config.practice_episodes == 1 ? "" : "s",
                       form_order(form, config).c_str());
  ImGui::Dummy(ImVec2(0, 4));
  ImGui::PushFont(fonts.large);
  if (!problem.empty()) ImGui::BeginDisabled();
  if (ImGui::Button("Start", ImVec2(220, 0))) choice.start = true;
  if (!problem.empty()) ImGui::EndDisabled();
  ImGui::PopFont();

  ImGui::Dummy(ImVec2(0, 14));
  folder_summary(form);
  ImGui::TextUnformatted("Unfinished sessions in the data folder");
  std::vector<const FolderSession*> unfinished;
  for (const FolderSession& s : form.folder.sessions)
    if (s.unfinished()) unfinished.push_back(&s);
  if (unfinished.empty()) {
    ImGui::TextColored(ImColor(gui_colors::kMuted), "None.");
  } else if (ImGui::BeginTable("##unfinished", 6, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg,
                               ImVec2(width, 0))) {
    // The start time is the longest cell ("2026-12-22T15:46:07.474Z"): it gets the most room.
    const std::pair<const char*, float> columns[] = {{"participant", 1.0f}, {"task", 0.8f},
                                                     {"device", 1.0f},      {"episodes", 0.8f},
                                                     {"started", 2.0f},     {"", 0.9f}};
    for (const auto& [header, weight] : columns)
      ImGui::TableSetupColumn(header, ImGuiTableColumnFlags_WidthStretch, weight);
    ImGui::TableHeadersRow();
    for (const FolderSession* u : unfinished) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("%d (%s)", u->participant, u->order.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(u->task.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(u->device.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%d", u->summary.episodes);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(u->started_at.c_str());
      ImGui::TableNextColumn();
      ImGui::PushID(u->path.c_str());
      if (u->state == "running")
        ImGui::TextColored(ImColor(gui_colors::kMuted), "in use");
      else if (ImGui::SmallButton("Resume"))
        choice.resume_path = u->path;
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  ImGui::EndGroup();
  ImGui::End();
  return choice;
}

}  // namespace mimi
