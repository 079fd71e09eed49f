// One SDL2 window with an OpenGL 3.3 core context and Dear ImGui on it, paced to 60 frames a
// second, with frame-time statistics and PNG screenshots of what it shows.
#pragma once

#include <SDL.h>
#include <imgui.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mimi {

struct GuiFonts {
  ImFont* body = nullptr;   // controls and running text
  ImFont* large = nullptr;  // participant-facing text, readable at a distance
  ImFont* title = nullptr;  // headings of the participant screens
};

// Frame intervals (start to start) in milliseconds, for the "never freezes" figures.
struct FrameStats {
  std::vector<double> intervals_ms;
  double fps() const;                    // over the last second of frames
  double percentile_ms(double q) const;  // over every frame so far
  double max_ms() const;
  // {"frames", "fps" (over all of them), "p50_ms", "p99_ms", "max_ms"}: what the events record.
  nlohmann::json summary() const;
};

class GuiWindow {
 public:
  // Throws std::runtime_error when there is no display or no OpenGL 3.3 context.
  GuiWindow(const std::string& title, int width, int height);
  ~GuiWindow();
  GuiWindow(const GuiWindow&) = delete;
  GuiWindow& operator=(const GuiWindow&) = delete;

  // Handles pending events (ImGui sees each first, then on_event); false once asked to close.
  bool poll_events(const std::function<void(const SDL_Event&)>& on_event);
  void begin_frame();
  // Renders, writes the screenshot if one was requested, swaps, and sleeps to the next 1/60 s.
  void end_frame();

  // Written at the end of the current frame; false afterwards if it could not be written.
  void request_screenshot(const std::string& path) { screenshot_path_ = path; }
  bool screenshot_failed() const { return screenshot_failed_; }

  void set_fullscreen(bool on);
  bool fullscreen() const { return fullscreen_; }
  ImVec2 size() const;
  SDL_Window* sdl() const { return window_; }
  const GuiFonts& fonts() const { return fonts_; }
  const FrameStats& frames() const { return frames_; }
  long frame_count() const { return frame_count_; }

 private:
  void load_fonts();
  bool write_screenshot(const std::string& path) const;

  SDL_Window* window_ = nullptr;
  SDL_GLContext gl_ = nullptr;
  GuiFonts fonts_;
  bool fullscreen_ = false;
  std::string screenshot_path_;
  bool screenshot_failed_ = false;
  FrameStats frames_;
  long frame_count_ = 0;
  std::chrono::steady_clock::time_point frame_start_, next_frame_;
};

// Colours of the participant screens: high contrast on a dark ground.
namespace gui_colors {
inline constexpr ImU32 kBackground = IM_COL32(20, 20, 24, 255);
inline constexpr ImU32 kText = IM_COL32(240, 240, 240, 255);
inline constexpr ImU32 kMuted = IM_COL32(170, 170, 180, 255);
inline constexpr ImU32 kAccent = IM_COL32(90, 160, 255, 255);
inline constexpr ImU32 kGood = IM_COL32(40, 200, 90, 255);
inline constexpr ImU32 kWarn = IM_COL32(240, 180, 40, 255);
}  // namespace gui_colors

// Text centred horizontally in the current window at the cursor's line, in the given font.
void centered_text(ImFont* font, ImU32 color, const std::string& text);
// A spinning arc around centre (for "the next interface is not ready yet").
void draw_spinner(ImDrawList* list, ImVec2 centre, float radius, ImU32 color, double seconds);

}  // namespace mimi
