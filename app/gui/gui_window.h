// One SDL2 window with an OpenGL 3.3 core context and a Dear ImGui context of its own, paced to 60
// frames a second, with frame-time statistics and PNG screenshots of what it shows. A second
// window (the experimenter's dashboard on another monitor) shares the first one's textures.
#pragma once

#include <SDL.h>
#include <imgui.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/gui/bidi_text.h"

namespace mimi {

// The participant's text sizes offered to the experimenter (on the setup screen and the dashboard),
// up to the largest a config allows; 50%, its smallest, is left to the config and --text-scale.
inline constexpr double kTextScales[] = {0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0};
// "125%"
inline std::string percent_text(double scale) {
  return std::to_string(std::lround(100 * scale)) + "%";
}

// The experimenter's controls use body; the participant's screens small, large and title, which
// are scale times their usual size (the study's text_scale), and so is the screens' layout.
struct GuiFonts {
  ImFont* body = nullptr;   // controls and running text
  ImFont* small = nullptr;  // the participant screens' hints
  ImFont* large = nullptr;  // participant-facing text, readable at a distance
  ImFont* title = nullptr;  // headings of the participant screens
  float scale = 1.0f;
};

// Frame intervals (start to start) in milliseconds, for the "never freezes" figures.
struct FrameStats {
  long frames = 0;                   // shown so far
  std::vector<double> intervals_ms;  // from each frame's start to the next's: frames - 1 of them
  double fps() const;                // over the last second of frames
  double percentile_ms(double q) const;  // over every frame so far
  double max_ms() const;
  // The frames that ended after the first `intervals` intervals (one an interval).
  FrameStats since(std::size_t intervals) const;
  // {"frames", "fps" (over all of them), "p50_ms", "p99_ms", "max_ms"}: what the events record.
  nlohmann::json summary() const;
};

// Throws UsageError naming the flag unless a screenshot can be written to path: its folder
// exists, nothing but a file has its name, and OpenCV writes its extension (.png, .jpg). Asked
// before a session starts, which a screenshot that cannot be written would end at once.
void require_screenshot_path(const std::string& flag, const std::string& path);

class GuiWindow {
 public:
  // The main window, centred on display (SDL's numbering, from 0) and no larger than it, taking
  // the keyboard focus once it shows. Throws std::runtime_error when there is no such display, no
  // display at all, or no OpenGL 3.3 context.
  GuiWindow(const std::string& title, int width, int height, int display = 0);
  // A second window, on the first display that is not main's when there is one (else at the top
  // left of main's): it shares main's textures (the camera preview draws in either) and leaves the
  // keyboard focus to main. main must outlive it.
  GuiWindow(const std::string& title, int width, int height, const GuiWindow& main);
  ~GuiWindow();
  GuiWindow(const GuiWindow&) = delete;
  GuiWindow& operator=(const GuiWindow&) = delete;

  // Handles pending events (ImGui sees each first, then on_event); false once asked to close.
  bool poll_events(const std::function<void(const SDL_Event&)>& on_event);
  // Makes this window's OpenGL and ImGui contexts current and starts its frame; draw into this
  // window alone until present().
  void begin_frame();
  // Renders, writes the screenshot if one was requested, and swaps.
  void present();
  // Sleeps to the next 1/60 s of this window's schedule.
  void wait_for_next_frame();
  void end_frame() {
    present();
    wait_for_next_frame();
  }
  // This window's ImGui sees the event (made current for it).
  void process_event(const SDL_Event& event);
  // While on, Left and Right reach ImGui swapped: ImGui moves a caret in reading order, so in a
  // field written right to left the caret then goes the way the arrow points, as the participant
  // sees it. A key pressed while on is released swapped too.
  void mirror_arrow_keys(bool on) { mirror_arrows_ = on; }
  // Adds text's characters to the fonts, which start with ImGui's Latin-1 alone (a larger atlas
  // slows every start): a translation's participant texts, and what is typed. The fonts are
  // rebuilt at the next begin_frame when any character is new; characters DejaVu Sans lacks come
  // from a CJK fallback font when one is installed (fonts-wqy-microhei).
  void add_glyphs(const std::string& text);
  // The participant fonts' scale (GuiFonts), from the next begin_frame on (kTextScales are the
  // sizes the setup screen and the dashboard offer).
  void set_text_scale(float scale);

  // Written at the end of the current frame; false afterwards if it could not be written.
  void request_screenshot(const std::string& path) { screenshot_path_ = path; }
  bool screenshot_failed() const { return screenshot_failed_; }
  bool screenshot_pending() const { return !screenshot_path_.empty(); }

  void set_fullscreen(bool on);
  bool fullscreen() const { return fullscreen_; }
  // Whether this window has the keyboard (SDL's input focus).
  bool has_keyboard() const { return SDL_GetWindowFlags(window_) & SDL_WINDOW_INPUT_FOCUS; }
  // Whether a text field of this window had the keyboard at the start of its last frame.
  bool wants_text() const { return wants_text_; }
  // Centres the window on display (a fullscreen one fills that display instead), no larger than
  // it; nothing happens for a display the desktop does not have.
  void move_to_display(int display);
  // The same for a monitor given by its desktop rectangle, as RandR lists it now. SDL's displays
  // may not be the monitors as they are (under X11 SDL 2.26 keeps a monitor switched off and
  // misses a mode change), so fullscreen there, now or by F11 later, is a borderless window
  // over that rectangle, until the window is moved to one of SDL's displays. So is fullscreen
  // without a window manager, on any display.
  void move_to_monitor(const SDL_Rect& monitor);
  ImVec2 size() const;
  void show(bool on);
  SDL_Window* sdl() const { return window_; }
  // The display the window is on (most of it, when it spans two).
  int display() const { return SDL_GetWindowDisplayIndex(window_); }
  Uint32 id() const { return SDL_GetWindowID(window_); }
  const GuiFonts& fonts() const { return fonts_; }
  const FrameStats& frames() const { return frames_; }
  long frame_count() const { return frames_.frames; }
  // "window 1280x800 on SDL's x11 driver, OpenGL 4.5 (...)": the app logs it once it has started
  // (an error in starting is then the one line on stderr), so a session's log names its renderer.
  const std::string& description() const { return description_; }

 private:
  void open(const std::string& title, int width, int height, int display, const GuiWindow* main);
  void load_fonts();
  bool write_screenshot(const std::string& path) const;
  void place_on_monitor();

  SDL_Window* window_ = nullptr;
  SDL_GLContext gl_ = nullptr;
  ImGuiContext* imgui_ = nullptr;
  bool takes_focus_ = true;  // until the keyboard is first granted (present)
  std::chrono::steady_clock::time_point opened_at_ = std::chrono::steady_clock::now();
  GuiFonts fonts_;
  ImFontGlyphRangesBuilder glyphs_;  // the characters the fonts hold
  ImVector<ImWchar> glyph_ranges_;   // built from glyphs_, read by the atlas while it builds
  float text_scale_ = 1.0f;
  bool fonts_stale_ = false;  // glyphs_ has characters the fonts have not, or the scale changed
  bool mirror_arrows_ = false;
  bool left_mirrored_ = false, right_mirrored_ = false;  // held down since a mirrored press
  bool fullscreen_ = false;
  bool wants_text_ = false;
  std::optional<SDL_Rect> monitor_;      // the monitor of the last move_to_monitor, while on it
  int windowed_w_ = 0, windowed_h_ = 0;  // the size to go back to from fullscreen there
  std::string description_;
  std::string screenshot_path_;
  bool screenshot_failed_ = false;
  FrameStats frames_;
  std::chrono::steady_clock::time_point frame_start_, next_frame_;
};

// Adds the app's fonts to atlas, holding the characters of ranges (a zero-ended list of pairs):
// DejaVu Sans, else ImGui's built-in font, with the CJK fallback merged in for what it lacks when
// with_fallback (and one is installed); the participant's at text_scale times their size.
GuiFonts add_fonts(ImFontAtlas& atlas, const ImWchar* ranges, bool with_fallback,
                   float text_scale = 1.0f);
// The font for what DejaVu Sans lacks: WenQuanYi Micro Hei has Chinese, Japanese kana and Korean
// Hangul whole (Droid Sans Fallback, the second choice, lacks Hangul syllables). assets/fonts/
// may hold either; "" when neither is found.
std::string fallback_font_file();
// Whether glyphs holds a character DejaVu Sans (Regular or Bold) lacks, as Chinese, Japanese and
// Korean are: only then is the fallback worth loading (about 15 MB and 40 ms). Without DejaVu
// Sans, any character beyond Latin-1 (ImGui's built-in font has no more).
bool needs_fallback(const ImFontGlyphRangesBuilder& glyphs);

// The desktop's displays as a person tells them apart, in SDL's numbering: "1: HDMI-1, 1920x1080
// at 1920,0", with "(no picture: ...)" after one that RandR says is dark (SDL still lists a
// monitor switched off). any is a window of the app, for its X display.
std::vector<std::string> display_names(SDL_Window* any);
// The display a second window goes on beside one on display: the first other one, else the same.
int display_beside(int display);

// The distinct characters of a UTF-8 text, in code-point order.
std::vector<ImWchar> characters_of(const std::string& text);

// Handles pending events for these windows (the first is the main one): each window's ImGui sees
// the events that are its own (those of no window go to the first), then on_event sees every
// one. False once the app is asked to quit or the first window to close.
bool poll_events(const std::vector<GuiWindow*>& windows,
                 const std::function<void(const SDL_Event&)>& on_event);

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
// Text written right to left is put in visual order first (bidi_text.h), as in wrapped_text.
void centered_text(ImFont* font, ImU32 color, const std::string& text);
// Text wrapped to the content region, each paragraph at its start: the left, or the right for a
// paragraph written right to left. wrapped_text_height: how tall it will be.
void wrapped_text(ImFont* font, ImU32 color, const std::string& text);
float wrapped_text_height(ImFont* font, const std::string& text);
// Where line starts in x when drawn in [left, right]: centred, or at its paragraph's start (the
// right for Hebrew and Arabic).
float line_x(const ImFont* font, float size, const VisualLine& line, float left, float right,
             bool centred);
// Draws lines (visual_lines' output) one under the other from top, each in [left, right] at
// line_x.
void draw_lines(ImDrawList* list, ImFont* font, float size, ImU32 color,
                const std::vector<VisualLine>& lines, float left, float right, float top,
                bool centred);
// A spinning arc around centre (for "the next interface is not ready yet").
void draw_spinner(ImDrawList* list, ImVec2 centre, float radius, ImU32 color, double seconds);

}  // namespace mimi
