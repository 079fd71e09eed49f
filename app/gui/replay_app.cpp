#include "app/gui/replay_app.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "app/cli_util.h"
#include "app/episode_replay.h"
#include "app/gui/camera_replay.h"
#include "app/gui/gui_window.h"
#include "app/gui/scene_draw.h"
#include "app/video_export.h"

namespace mimi {

namespace {
constexpr double kSpeeds[] = {0.25, 0.5, 1.0, 2.0, 4.0, 8.0};

// What the viewer shows: one episode, loaded and re-simulated, and where the playhead is.
struct ReplayState {
  ReplayIndex index;
  int current = -1;  // index into index.items
  ReplayFrames frames;
  std::vector<nlohmann::json> readings;  // per frame: the device's reading at that step
  std::string damaged;  // why the current episode cannot be shown; empty when it can
  int frame = 0;
  bool playing = false;
  double speed = 1.0;
  double carry = 0.0;  // playback time not yet turned into frames (seconds)
};

void load_episode(ReplayState& s, const Recorder& recorder, int item) {
  if (item == s.current) return;
  const ReplayItem& it = s.index.items[item];
  s.frames = {};
  s.readings.clear();
  s.damaged.clear();
  try {
    const EpisodeRecord e = recorder.episode(it.episode.id, true);
    s.frames = replay_episode(s.index.session.task, e);
    for (const StepRecord& step : e.steps) s.readings.push_back(step.device);
    // The final state's frame shows the last step's camera frame.
    s.readings.push_back(e.steps.empty() ? nlohmann::json() : e.steps.back().device);
  } catch (const std::invalid_argument& e) {
    // A damaged episode is said in its place; the others stay there to be watched.
    s.damaged = e.what();
  } catch (const std::runtime_error& e) {  // SQLite's: the file damaged while it is shown
    s.damaged = e.what();
  }
  if (!s.damaged.empty()) s.playing = false;
  s.current = item;
  s.frame = 0;
  s.carry = 0;
}

// Horizontal bars of a vector with entries in [-1, 1], centred on zero.
void draw_vector_bars(const char* label, const Eigen::VectorXd& v, ImU32 color) {
  ImGui::TextUnformatted(label);
  ImDrawList* list = ImGui::GetWindowDrawList();
  const float w = 180.0f, h = ImGui::GetTextLineHeight() * 0.7f;
  for (int i = 0; i < v.size(); ++i) {
    ImGui::SameLine(i == 0 ? 90.0f : 0.0f);
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const float mid = p.x + w / 2, y = p.y + ImGui::GetTextLineHeight() * 0.15f;
    list->AddRectFilled(ImVec2(p.x, y), ImVec2(p.x + w, y + h), IM_COL32(45, 45, 52, 255));
    const float end = mid + static_cast<float>(std::clamp(v[i], -1.0, 1.0)) * w / 2;
    list->AddRectFilled(ImVec2(std::min(mid, end), y), ImVec2(std::max(mid, end), y + h), color);
    ImGui::Dummy(ImVec2(w + 8, ImGui::GetTextLineHeight()));
  }
}

// The experimenter's notes under the episodes; clicking one shows the episode it was written in.
void draw_note_list(ReplayState& s, const Recorder& recorder) {
  if (s.index.notes.empty()) return;
  ImGui::Separator();
  ImGui::TextUnformatted("Notes");
  const int episodes = static_cast<int>(s.index.items.size());
  for (std::size_t i = 0; i < s.index.notes.size(); ++i) {
    const SessionNote& note = s.index.notes[i];
    const int episode = episode_of_note(note, episodes);
    const std::string stage = note.where.value("stage", "");
    const std::string label = fmt::format(
        "{}  {}###note{}",
        stage == "after" || stage == "interrupted" ? stage : fmt::format("#{}", episode), note.text,
        i);
    if (ImGui::Selectable(label.c_str(), false)) load_episode(s, recorder, episode - 1);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s  %s", note.time.c_str(), note.text.c_str());
  }
}

void draw_episode_list(ReplayState& s, const Recorder& recorder) {
  ImGui::BeginChild("##episodes", ImVec2(360, 0), true);
  int shown_block = -1;
  bool open = false;
  for (std::size_t i = 0; i < s.index.items.size(); ++i) {
    const ReplayItem& it = s.index.items[i];
    if (it.block.id != shown_block) {
      if (open) ImGui::TreePop();
      shown_block = it.block.id;
      char label[160];
      const std::string name =
          it.block.phase == "practice"
              ? "Practice"
              : it.block.phase + " " + std::to_string(it.block.phase_index + 1);
      if (it.block.mi)
        std::snprintf(label, sizeof label, "%s   %s   MI %.2f###b%d", name.c_str(),
                      vector_text(it.block.params).c_str(), *it.block.mi, it.block.id);
      else
        std::snprintf(label, sizeof label, "%s   %s###b%d", name.c_str(),
                      vector_text(it.block.params).c_str(), it.block.id);
      const bool contains_current =
          s.current >= 0 && s.index.items[s.current].block.id == it.block.id;
      if (contains_current) ImGui::SetNextItemOpen(true, ImGuiCond_Once);
      open = ImGui::TreeNodeEx(label, ImGuiTreeNodeFlags_SpanAvailWidth);
    }
    if (!open) continue;
    char label[128];
    std::snprintf(label, sizeof label, "#%d  %s  %.3f  %d steps", it.number,
                  it.episode.success ? "hit " : "miss", it.episode.true_reward, it.episode.length);
    if (ImGui::Selectable(label, static_cast<int>(i) == s.current))
      load_episode(s, recorder, static_cast<int>(i));
  }
  if (open) ImGui::TreePop();
  draw_note_list(s, recorder);
  ImGui::EndChild();
}

// The camera frame of the step shown, its top left at `at`, `width` wide, with its file and number
// under it, or why there is none.
void draw_camera_frame(CameraReplay& camera, const nlohmann::json& reading, ImVec2 at, float width,
                       ImFont* font) {
  ImDrawList* list = ImGui::GetWindowDrawList();
  const float line = font->FontSize;
  if (const ImTextureID tex = camera.show(reading)) {
    const ImVec2 max(at.x + width, at.y + width / camera.aspect());
    list->AddImage(tex, at, max);
    list->AddText(font, line, ImVec2(at.x, max.y + 4), IM_COL32(200, 200, 205, 255),
                  camera.caption().c_str());
  } else {
    list->AddText(font, line, at, ImColor(gui_colors::kWarn), camera.why().c_str(), nullptr, width);
  }
}

void advance(ReplayState& s, double dt, const Recorder& recorder) {
  if (!s.playing) return;
  s.carry += dt * s.speed;
  const double period = s.index.step_period_ms / 1000.0;
  while (s.playing && s.carry >= period) {  // a damaged episode stops the playing
    s.carry -= period;
    if (s.frame + 1 < static_cast<int>(s.frames.scenes.size())) {
      ++s.frame;
    } else if (s.current + 1 < static_cast<int>(s.index.items.size())) {
      load_episode(s, recorder, s.current + 1);  // play on into the next episode
    } else {
      s.playing = false;
      break;
    }
  }
}
}  // namespace

int run_replay_app(const ReplayAppOptions& o) {
  ReplayState s;
  s.index = load_replay_index(o.recording);
  if (s.index.items.empty()) throw UsageError(o.recording + " has no recorded episodes to replay");
  if (o.episode < 1 || o.episode > static_cast<int>(s.index.items.size()))
    throw UsageError("--episode must be between 1 and " + std::to_string(s.index.items.size()));
  if (std::find(std::begin(kSpeeds), std::end(kSpeeds), o.speed) == std::end(kSpeeds))
    throw UsageError("--speed must be one of 0.25, 0.5, 1, 2, 4, 8");
  if (!o.screenshot.empty()) require_screenshot_path("--screenshot", o.screenshot);
  Recorder recorder = Recorder::open_to_read(o.recording);
  load_episode(s, recorder, o.episode - 1);
  s.frame = std::clamp(o.frame, 0, std::max(0, static_cast<int>(s.frames.scenes.size()) - 1));
  s.playing = o.play;
  s.speed = o.speed;

  GuiWindow window("MIMI Studio replay: " + o.recording, o.width, o.height, o.display);
  std::optional<CameraReplay> camera;  // a webcam session's kept frames
  const nlohmann::json& source = s.index.session.source;
  if (source.is_object() && source.value("device", "") == "webcam") camera.emplace(o.recording);
  spdlog::info("{}", window.description());
  auto last = std::chrono::steady_clock::now();
  bool open = true;
  while (open) {
    open = window.poll_events([&](const SDL_Event& e) {
      if (e.type == SDL_KEYDOWN && e.key.keysym.sym == SDLK_SPACE && !ImGui::GetIO().WantTextInput)
        s.playing = !s.playing;
    });
    const auto now = std::chrono::steady_clock::now();
    advance(s, std::chrono::duration<double>(now - last).count(), recorder);
    last = now;
    window.begin_frame();
    const ImGuiViewport* viewport = ImGui::GetMainViewport();
    ImGui::SetNextWindowPos(viewport->Pos);
    ImGui::SetNextWindowSize(viewport->Size);
    ImGui::Begin("##replay", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
    draw_episode_list(s, recorder);
    ImGui::SameLine();
    ImGui::BeginGroup();
    const ReplayItem& item = s.index.items[s.current];
    const SessionRecord& session = s.index.session;
    ImGui::Text("Participant %d, task %s, order %s, %s", session.participant, session.task.c_str(),
                session.phase_order.c_str(), s.index.state.c_str());
    const int count = static_cast<int>(s.frames.scenes.size());
    if (count == 0) {
      ImGui::TextColored(ImColor(gui_colors::kWarn), "Episode %d cannot be shown:", item.number);
      ImGui::PushTextWrapPos(0.0f);
      ImGui::TextUnformatted(s.damaged.c_str());
      ImGui::PopTextWrapPos();
    } else {
      ImGui::TextUnformatted(replay_caption(item, s.frame, count).c_str());
      ImGui::TextUnformatted(params_caption(item.block).c_str());
      if (s.frames.diverged_at >= 0)
        ImGui::TextColored(ImColor(gui_colors::kWarn),
                           "The re-simulation departs from the recorded states at step %d.",
                           s.frames.diverged_at);
      // The task, as large as fits above the controls.
      const float controls = ImGui::GetTextLineHeightWithSpacing() * 4.5f;
      const ImVec2 at = ImGui::GetCursorScreenPos();
      const ImVec2 avail = ImGui::GetContentRegionAvail();
      const ImVec2 view(avail.x, std::max(100.0f, avail.y - controls));
      // A webcam session's camera frame to the right of the task, as wide as 40 % of the view.
      const float camera_w = camera ? std::floor(view.x * 0.4f) : 0.0f;
      const ImVec2 scene_max(at.x + view.x - (camera ? camera_w + 8 : 0.0f), at.y + view.y);
      draw_scene(ImGui::GetWindowDrawList(), s.frames.scenes[s.frame], at, scene_max,
                 window.fonts().body);
      if (camera)
        draw_camera_frame(*camera, s.readings[s.frame], ImVec2(scene_max.x + 8, at.y), camera_w,
                          window.fonts().body);
      ImGui::Dummy(view);
      draw_vector_bars("command", s.frames.commands[s.frame], IM_COL32(240, 180, 40, 255));
      draw_vector_bars("action", s.frames.actions[s.frame], IM_COL32(90, 160, 255, 255));
      if (ImGui::Button(s.playing ? "Pause" : "Play", ImVec2(90, 0))) s.playing = !s.playing;
      ImGui::SameLine();
      ImGui::SetNextItemWidth(110);
      char speed_label[16];
      std::snprintf(speed_label, sizeof speed_label, "%gx", s.speed);
      if (ImGui::BeginCombo("##speed", speed_label)) {
        for (double v : kSpeeds) {
          std::snprintf(speed_label, sizeof speed_label, "%gx", v);
          if (ImGui::Selectable(speed_label, v == s.speed)) s.speed = v;
        }
        ImGui::EndCombo();
      }
      ImGui::SameLine();
      ImGui::SetNextItemWidth(-1);
      if (ImGui::SliderInt("##timeline", &s.frame, 0, count - 1, "step %d")) s.carry = 0;
    }
    ImGui::EndGroup();
    ImGui::End();
    if (!o.screenshot.empty() && window.frame_count() + 1 >= o.after_frames) {
      window.request_screenshot(o.screenshot);
      open = false;
    }
    window.end_frame();
  }
  if (!o.screenshot.empty() && window.screenshot_failed())
    throw UsageError("no screenshot written to " + o.screenshot);
  return 0;
}

}  // namespace mimi
