#include "app/gui/gui_window.h"

#include <GL/gl.h>
#include <imgui_impl_opengl3.h>
#include <imgui_impl_sdl.h>
#include <spdlog/spdlog.h>
#include <stb/stb_truetype.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "app/cli_util.h"
#include "app/gui/bidi_text.h"
#include "app/gui/display_watch.h"
#include "engine/stats.h"

namespace mimi {

void require_screenshot_path(const std::string& flag, const std::string& path) {
  require_folder_of(flag, path);
  require_file_or_nothing_at(flag, path);
  if (!cv::haveImageWriter(path))
    throw UsageError(flag + " " + path + ": not an image file name (.png or .jpg)");
}

namespace {
using Clock = std::chrono::steady_clock;
constexpr auto kFramePeriod = std::chrono::microseconds(16667);

// The font file: the project's assets/fonts, else the Debian package's folder; "" if neither.
std::string find_font(const char* name, const char* debian_dir) {
  for (const std::string& dir :
       {std::string(MIMI_ASSETS_DIR) + "/fonts", std::string(debian_dir)}) {
    const std::string path = dir + "/" + name;
    if (std::filesystem::exists(path)) return path;
  }
  return "";
}
}  // namespace

std::string fallback_font_file() {
  const std::string wqy = find_font("wqy-microhei.ttc", "/usr/share/fonts/truetype/wqy");
  return wqy.empty() ? find_font("DroidSansFallbackFull.ttf", "/usr/share/fonts/truetype/droid")
                     : wqy;
}

namespace {
// DejaVu Sans Regular and Bold ("" for one not found).
struct DejaVuFiles {
  std::string regular, bold;
};
DejaVuFiles dejavu_files() {
  const char* dir = "/usr/share/fonts/truetype/dejavu";
  return {find_font("DejaVuSans.ttf", dir), find_font("DejaVuSans-Bold.ttf", dir)};
}

// Whether the font file has a glyph for every character of glyphs from U+0100 on (Latin-1 is in
// every font the app loads); false for a file it cannot read.
bool font_has_all(const std::string& path, const ImFontGlyphRangesBuilder& glyphs) {
  std::ifstream in(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  stbtt_fontinfo font;
  if (data.empty() || !stbtt_InitFont(&font, bytes, stbtt_GetFontOffsetForIndex(bytes, 0)))
    return false;
  for (unsigned c = 0x100; c <= IM_UNICODE_CODEPOINT_MAX; ++c)
    if (glyphs.GetBit(c) && stbtt_FindGlyphIndex(&font, static_cast<int>(c)) == 0) return false;
  return true;
}
}  // namespace

bool needs_fallback(const ImFontGlyphRangesBuilder& glyphs) {
  bool beyond_latin1 = false;
  for (unsigned c = 0x100; c <= IM_UNICODE_CODEPOINT_MAX && !beyond_latin1; ++c)
    beyond_latin1 = glyphs.GetBit(c);
  if (!beyond_latin1) return false;
  const DejaVuFiles dejavu = dejavu_files();
  return !font_has_all(dejavu.regular, glyphs) ||
         (!dejavu.bold.empty() && !font_has_all(dejavu.bold, glyphs));
}

double FrameStats::fps() const {
  double total = 0;
  int n = 0;
  for (auto it = intervals_ms.rbegin(); it != intervals_ms.rend() && total < 1000.0; ++it, ++n)
    total += *it;
  return total > 0 ? 1000.0 * n / total : 0.0;
}

double FrameStats::percentile_ms(double q) const {
  return intervals_ms.empty() ? 0.0 : percentile(intervals_ms, q);
}

double FrameStats::max_ms() const {
  return intervals_ms.empty() ? 0.0 : *std::max_element(intervals_ms.begin(), intervals_ms.end());
}

FrameStats FrameStats::since(std::size_t intervals) const {
  FrameStats later;
  later.intervals_ms.assign(intervals_ms.begin() + std::min(intervals, intervals_ms.size()),
                            intervals_ms.end());
  later.frames = static_cast<long>(later.intervals_ms.size());
  return later;
}

nlohmann::json FrameStats::summary() const {
  const double total_ms = std::accumulate(intervals_ms.begin(), intervals_ms.end(), 0.0);
  return {{"frames", frames},
          {"fps", total_ms > 0 ? 1000.0 * intervals_ms.size() / total_ms : 0.0},
          {"p50_ms", percentile_ms(0.5)},
          {"p99_ms", percentile_ms(0.99)},
          {"max_ms", max_ms()}};
}

GuiWindow::GuiWindow(const std::string& title, int width, int height, int display) {
  open(title, width, height, display, nullptr);
}

GuiWindow::GuiWindow(const std::string& title, int width, int height, const GuiWindow& main) {
  open(title, width, height, -1, &main);
}

void GuiWindow::open(const std::string& title, int width, int height, int display,
                     const GuiWindow* main) {
  const auto unset = [](const char* name) { return !std::getenv(name) || !*std::getenv(name); };
  if (unset("DISPLAY") && unset("WAYLAND_DISPLAY") && unset("SDL_VIDEODRIVER"))
    throw std::runtime_error("no display: DISPLAY is not set (run it on a desktop, or under Xvfb)");
  // A window's close button is that window's close request alone (the app may ask first), and
  // SDL_QUIT means a signal: the system or a script ending the app.
  SDL_SetHint(SDL_HINT_QUIT_ON_LAST_WINDOW_CLOSE, "0");
  // SDL counts its initialisations: each window takes one and gives it back when it closes.
  if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_TIMER) != 0)
    throw std::runtime_error(std::string("no display: ") + SDL_GetError());
  const auto fail = [&](const std::string& what) {
    const std::string error = what + SDL_GetError();
    if (gl_) SDL_GL_DeleteContext(gl_);
    if (window_) SDL_DestroyWindow(window_);
    SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_TIMER);
    if (main) SDL_GL_MakeCurrent(main->window_, main->gl_);
    throw std::runtime_error(error);
  };
  // Without a display SDL falls back to drivers nobody can see; use them only when asked to.
  const std::string driver = SDL_GetCurrentVideoDriver() ? SDL_GetCurrentVideoDriver() : "";
  if ((driver == "offscreen" || driver == "dummy") && !std::getenv("SDL_VIDEODRIVER")) {
    SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_TIMER);
    throw std::runtime_error("no display: DISPLAY is unset or unreachable (set SDL_VIDEODRIVER=" +
                             driver + " to draw off screen anyway)");
  }
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_PROFILE_MASK, SDL_GL_CONTEXT_PROFILE_CORE);
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_MAJOR_VERSION, 3);
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_MINOR_VERSION, 3);
  SDL_GL_SetAttribute(SDL_GL_DOUBLEBUFFER, 1);
  const int displays = SDL_GetNumVideoDisplays();
  int x = 0, y = 0;
  if (main) {
    takes_focus_ = false;
    // A second window: on another display that is lit, or else at the top left of main's, clear
    // of its centre.
    const int beside = main->display();
    display = display_beside(beside);
    if (!display_is_lit(main->window_, display)) display = beside;
    SDL_Rect bounds{};
    SDL_GetDisplayBounds(display, &bounds);
    x = display == beside ? bounds.x : SDL_WINDOWPOS_CENTERED_DISPLAY(display);
    y = display == beside ? bounds.y : SDL_WINDOWPOS_CENTERED_DISPLAY(display);
    SDL_GL_MakeCurrent(main->window_, main->gl_);  // the context the new one shares with
    SDL_GL_SetAttribute(SDL_GL_SHARE_WITH_CURRENT_CONTEXT, 1);
  } else {
    if (display < 0 || display >= displays) {
      SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_TIMER);
      throw std::runtime_error("there is no display " + std::to_string(display) +
                               ": this desktop has " + std::to_string(displays) +
                               " (numbered from 0)");
    }
    x = y = SDL_WINDOWPOS_CENTERED_DISPLAY(display);
  }
  SDL_Rect usable;
  if (SDL_GetDisplayUsableBounds(display, &usable) == 0) {
    width = std::min(width, usable.w);
    height = std::min(height, usable.h);
  }
  window_ = SDL_CreateWindow(title.c_str(), x, y, width, height,
                             SDL_WINDOW_OPENGL | SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI);
  if (!window_) fail("cannot open a window: ");
  gl_ = SDL_GL_CreateContext(window_);
  SDL_GL_SetAttribute(SDL_GL_SHARE_WITH_CURRENT_CONTEXT, 0);
  if (!gl_) fail("no OpenGL 3.3 core context: ");
  SDL_GL_MakeCurrent(window_, gl_);
  description_ = fmt::format("window {}x{} on SDL's {} driver, OpenGL {} ({})", width, height,
                             SDL_GetCurrentVideoDriver(),
                             reinterpret_cast<const char*>(glGetString(GL_VERSION)),
                             reinterpret_cast<const char*>(glGetString(GL_RENDERER)));
  SDL_GL_SetSwapInterval(0);  // the loop paces itself: a vsync that Xvfb lacks must not decide it

  IMGUI_CHECKVERSION();
  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is the program's, not a file's left from the last run
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 6.0f;
  style.FrameRounding = 4.0f;
  style.FramePadding = ImVec2(10, 6);
  style.ItemSpacing = ImVec2(10, 8);
  style.WindowPadding = ImVec2(16, 14);
  style.Colors[ImGuiCol_WindowBg] = ImColor(gui_colors::kBackground);
  glyphs_.AddRanges(io.Fonts->GetGlyphRangesDefault());
  load_fonts();
  ImGui_ImplSDL2_InitForOpenGL(window_, gl_);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  frame_start_ = next_frame_ = Clock::now();
  // Mapping this window gave it the keyboard where no window manager decides: give it back, or
  // the participant's first key presses would go to the dashboard.
  if (main) SDL_SetWindowInputFocus(main->window_);
}

GuiWindow::~GuiWindow() {
  SDL_GL_MakeCurrent(window_, gl_);
  ImGui::SetCurrentContext(imgui_);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplSDL2_Shutdown();
  ImGui::DestroyContext(imgui_);
  SDL_GL_DeleteContext(gl_);
  SDL_DestroyWindow(window_);
  SDL_QuitSubSystem(SDL_INIT_VIDEO | SDL_INIT_TIMER);
  if (SDL_WasInit(0) == 0) SDL_Quit();
}

void GuiWindow::load_fonts() {
  glyph_ranges_.clear();
  glyphs_.BuildRanges(&glyph_ranges_);
  fonts_ =
      add_fonts(*ImGui::GetIO().Fonts, glyph_ranges_.Data, needs_fallback(glyphs_), text_scale_);
  ImGui::GetIO().FontDefault = fonts_.body;
}

GuiFonts add_fonts(ImFontAtlas& atlas, const ImWchar* ranges, bool with_fallback,
                   float text_scale) {
  const auto [regular, bold] = dejavu_files();
  const std::string fallback = with_fallback ? fallback_font_file() : "";
  const auto load = [&](const std::string& path, float size) -> ImFont* {
    ImFont* font =
        path.empty() ? nullptr : atlas.AddFontFromFileTTF(path.c_str(), size, nullptr, ranges);
    if (!font) {
      ImFontConfig config;
      config.SizePixels = size;  // the built-in bitmap font, scaled: legible, if plainer
      font = atlas.AddFontDefault(&config);
    }
    if (!fallback.empty()) {  // merged: it adds only the glyphs the first font lacks
      ImFontConfig merge;
      merge.MergeMode = true;
      atlas.AddFontFromFileTTF(fallback.c_str(), size, &merge, ranges);
    }
    return font;
  };
  GuiFonts fonts;
  fonts.scale = text_scale;
  fonts.body = load(regular, 20.0f);
  fonts.small = text_scale == 1.0f ? fonts.body : load(regular, 20.0f * text_scale);
  fonts.large = load(regular, 32.0f * text_scale);
  fonts.title = load(bold.empty() ? regular : bold, 52.0f * text_scale);
  return fonts;
}

namespace {
// The window an event is for; 0 for an event of none (quit, a keymap change).
Uint32 window_of(const SDL_Event& e) {
  switch (e.type) {
    case SDL_WINDOWEVENT:
      return e.window.windowID;
    case SDL_KEYDOWN:
    case SDL_KEYUP:
      return e.key.windowID;
    case SDL_TEXTEDITING:
      return e.edit.windowID;
    case SDL_TEXTINPUT:
      return e.text.windowID;
    case SDL_MOUSEMOTION:
      return e.motion.windowID;
    case SDL_MOUSEBUTTONDOWN:
    case SDL_MOUSEBUTTONUP:
      return e.button.windowID;
    case SDL_MOUSEWHEEL:
      return e.wheel.windowID;
    default:
      return 0;
  }
}
}  // namespace

bool poll_events(const std::vector<GuiWindow*>& windows,
                 const std::function<void(const SDL_Event&)>& on_event) {
  bool open = true;
  SDL_Event event;
  while (SDL_PollEvent(&event)) {
    const Uint32 id = window_of(event);
    GuiWindow* target = windows.front();
    for (GuiWindow* w : windows)
      if (w->id() == id) target = w;
    target->process_event(event);
    // A press gives its window the keyboard, as a window manager does (a study machine often runs
    // none): SDL captures the pointer for the window with the keyboard while a button is held, and
    // a press held in another window of ours would be released over nothing there.
    if (event.type == SDL_MOUSEBUTTONDOWN && windows.size() > 1 && !target->has_keyboard())
      SDL_SetWindowInputFocus(target->sdl());
    // What is typed (an input method's Chinese, say) is drawn from the next frame on, in every
    // window, since one can show what another was typed in (the strategy answer typed on the
    // dashboard shows on the participant's screen); an Arabic letter in all its forms, as the
    // next letters typed will join it.
    if (event.type == SDL_TEXTINPUT)
      for (GuiWindow* w : windows) w->add_glyphs(joining_forms(event.text.text));
    if (event.type == SDL_QUIT) open = false;
    if (event.type == SDL_WINDOWEVENT && event.window.event == SDL_WINDOWEVENT_CLOSE &&
        id == windows.front()->id())
      open = false;
    if (on_event) on_event(event);
  }
  return open;
}

bool GuiWindow::poll_events(const std::function<void(const SDL_Event&)>& on_event) {
  return mimi::poll_events({this}, on_event);
}

std::vector<ImWchar> characters_of(const std::string& text) {
  ImFontGlyphRangesBuilder used;
  used.AddText(text.c_str());
  std::vector<ImWchar> characters;
  for (unsigned c = 0; c <= IM_UNICODE_CODEPOINT_MAX; ++c)
    if (used.GetBit(c)) characters.push_back(static_cast<ImWchar>(c));
  return characters;
}

void GuiWindow::add_glyphs(const std::string& text) {
  // Participant texts are drawn shaped, what is typed as typed.
  const std::string drawn = has_right_to_left(text) ? text + shaped(text) : text;
  for (const ImWchar c : characters_of(drawn))
    if (!glyphs_.GetBit(c)) {
      glyphs_.AddChar(c);
      fonts_stale_ = true;
    }
}

void GuiWindow::set_text_scale(float scale) {
  if (scale == text_scale_) return;
  text_scale_ = scale;
  fonts_stale_ = true;
}

void GuiWindow::process_event(const SDL_Event& event) {
  // Left and Right swapped while mirror_arrows_; a key is released as it was pressed.
  SDL_Event seen = event;
  const bool key_event = event.type == SDL_KEYDOWN || event.type == SDL_KEYUP;
  const SDL_Scancode key = key_event ? event.key.keysym.scancode : SDL_SCANCODE_UNKNOWN;
  if (key == SDL_SCANCODE_LEFT || key == SDL_SCANCODE_RIGHT) {
    bool& mirrored = key == SDL_SCANCODE_LEFT ? left_mirrored_ : right_mirrored_;
    if (event.type == SDL_KEYDOWN) mirrored = mirror_arrows_;
    if (mirrored) {
      seen.key.keysym.scancode = key == SDL_SCANCODE_LEFT ? SDL_SCANCODE_RIGHT : SDL_SCANCODE_LEFT;
      seen.key.keysym.sym = key == SDL_SCANCODE_LEFT ? SDLK_RIGHT : SDLK_LEFT;
    }
    if (event.type == SDL_KEYUP) mirrored = false;
  }
  ImGui::SetCurrentContext(imgui_);
  ImGui_ImplSDL2_ProcessEvent(&seen);
}

void GuiWindow::begin_frame() {
  const auto now = Clock::now();
  if (frames_.frames > 0)
    frames_.intervals_ms.push_back(
        std::chrono::duration<double, std::milli>(now - frame_start_).count());
  frame_start_ = now;
  SDL_GL_MakeCurrent(window_, gl_);
  ImGui::SetCurrentContext(imgui_);
  if (fonts_stale_) {
    ImGui::GetIO().Fonts->Clear();
    load_fonts();
    if (frames_.frames > 0) {  // else the first NewFrame makes the texture
      ImGui_ImplOpenGL3_DestroyFontsTexture();
      ImGui_ImplOpenGL3_CreateFontsTexture();
      ImGui::GetIO().Fonts->ClearTexData();
    }
    fonts_stale_ = false;
  }
  ImGui_ImplOpenGL3_NewFrame();
  // The fonts' texture is on the GPU from the first frame on: free the atlas's pixels here.
  if (frames_.frames == 0) ImGui::GetIO().Fonts->ClearTexData();
  ImGui_ImplSDL2_NewFrame();
  // Over this window, take the pointer from SDL's motion events: the backend reads X11's global
  // pointer, which lags a pointer that is warped (xdotool, some remote desktops).
  if (SDL_GetMouseFocus() == window_) {
    int x = 0, y = 0;
    SDL_GetMouseState(&x, &y);
    ImGui::GetIO().MousePos = ImVec2(static_cast<float>(x), static_cast<float>(y));
  }
  ImGui::NewFrame();
  wants_text_ = ImGui::GetIO().WantTextInput;
}

void GuiWindow::present() {
  ImGui::Render();
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
  glViewport(0, 0, static_cast<int>(display.x * scale.x), static_cast<int>(display.y * scale.y));
  const ImVec4 bg = ImColor(gui_colors::kBackground);
  glClearColor(bg.x, bg.y, bg.z, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (!screenshot_path_.empty()) {
    screenshot_failed_ = !write_screenshot(screenshot_path_);
    screenshot_path_.clear();
  }
  SDL_GL_SwapWindow(window_);
  ++frames_.frames;
  // Take the keyboard once the window is mapped (a study machine often runs no window manager to
  // give it): asked for until it is granted, for 10 s at most, and never again. Asked for after,
  // it would take the keys from where the experimenter put them (the dashboard's window).
  if (takes_focus_) {
    if (has_keyboard() || Clock::now() - opened_at_ > std::chrono::seconds(10))
      takes_focus_ = false;
    else
      SDL_SetWindowInputFocus(window_);
  }
}

void GuiWindow::wait_for_next_frame() {
  // Sleep to the next frame time; after a stall, start the schedule afresh instead of racing.
  next_frame_ += kFramePeriod;
  const auto now = Clock::now();
  if (next_frame_ < now) next_frame_ = now;
  std::this_thread::sleep_until(next_frame_);
}

bool GuiWindow::write_screenshot(const std::string& path) const {
  int w = 0, h = 0;
  SDL_GL_GetDrawableSize(window_, &w, &h);
  cv::Mat rgba(h, w, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);  // OpenGL's rows start at the bottom
  try {
    return cv::imwrite(path, bgr);
  } catch (const cv::Exception&) {
    return false;
  }
}

void GuiWindow::set_fullscreen(bool on) {
  if (on && !fullscreen_ && !monitor_ && !has_window_manager(window_)) {
    // No window manager (a study machine often runs none): SDL's fullscreen would leave the
    // window as it is while ImGui drew for the whole display, its buttons off their places. A
    // borderless window over the display looks the same to the participant.
    const SDL_Rect monitor = display_bounds_now(lit_monitors(window_), display());
    if (!SDL_RectEmpty(&monitor)) {
      SDL_GetWindowSize(window_, &windowed_w_, &windowed_h_);
      monitor_ = monitor;
    }
  }
  fullscreen_ = on;
  if (monitor_)
    place_on_monitor();
  else
    SDL_SetWindowFullscreen(window_, on ? SDL_WINDOW_FULLSCREEN_DESKTOP : 0);
}

void GuiWindow::move_to_display(int display) {
  SDL_Rect usable;
  if (display < 0 || display >= SDL_GetNumVideoDisplays() ||
      SDL_GetDisplayUsableBounds(display, &usable) != 0)
    return;
  // After a mode change SDL's rectangle is stale, and so would its fullscreen be: the monitor's
  // own rectangle is the one to fit.
  SDL_Rect bounds{};
  SDL_GetDisplayBounds(display, &bounds);
  const SDL_Rect now = display_bounds_now(lit_monitors(window_), display);
  if (!SDL_RectEquals(&now, &bounds)) return move_to_monitor(now);
  const bool full = fullscreen_;
  if (full) set_fullscreen(false);  // fullscreen stays on the display it started on
  if (monitor_) {
    monitor_.reset();
    SDL_SetWindowBordered(window_, SDL_TRUE);
  }
  int w = 0, h = 0;
  SDL_GetWindowSize(window_, &w, &h);
  SDL_SetWindowSize(window_, std::min(w, usable.w), std::min(h, usable.h));
  SDL_SetWindowPosition(window_, SDL_WINDOWPOS_CENTERED_DISPLAY(display),
                        SDL_WINDOWPOS_CENTERED_DISPLAY(display));
  if (full) set_fullscreen(true);
}

void GuiWindow::move_to_monitor(const SDL_Rect& monitor) {
  // The size to keep when windowed, and to go back to from fullscreen there.
  if (fullscreen_ && !monitor_) SDL_SetWindowFullscreen(window_, 0);
  if (!fullscreen_ || !monitor_) SDL_GetWindowSize(window_, &windowed_w_, &windowed_h_);
  monitor_ = monitor;
  place_on_monitor();
}

void GuiWindow::place_on_monitor() {
  const SDL_Rect& m = *monitor_;
  SDL_SetWindowBordered(window_, fullscreen_ ? SDL_FALSE : SDL_TRUE);
  const int w = fullscreen_ ? m.w : std::min(windowed_w_, m.w);
  const int h = fullscreen_ ? m.h : std::min(windowed_h_, m.h);
  SDL_SetWindowSize(window_, w, h);
  SDL_SetWindowPosition(window_, m.x + (m.w - w) / 2, m.y + (m.h - h) / 2);
}

int display_beside(int display) {
  return SDL_GetNumVideoDisplays() < 2 ? display : display == 0 ? 1 : 0;
}

std::vector<std::string> display_names(SDL_Window* any) {
  const std::optional<std::vector<SDL_Rect>> lit = lit_monitors(any);
  std::vector<std::string> names;
  for (int d = 0; d < SDL_GetNumVideoDisplays(); ++d) {
    const SDL_Rect b = display_bounds_now(lit, d);
    const char* name = SDL_GetDisplayName(d);
    names.push_back(std::to_string(d) + ": " + (name ? name : "display") + ", " +
                    std::to_string(b.w) + "x" + std::to_string(b.h) + " at " + std::to_string(b.x) +
                    "," + std::to_string(b.y) +
                    (display_is_lit(lit, d) ? "" : " (no picture: switched off or unplugged)"));
  }
  return names;
}

ImVec2 GuiWindow::size() const {
  int w = 0, h = 0;
  SDL_GetWindowSize(window_, &w, &h);
  return ImVec2(static_cast<float>(w), static_cast<float>(h));
}

void GuiWindow::show(bool on) {
  if (on)
    SDL_ShowWindow(window_);
  else
    SDL_HideWindow(window_);
}

float line_x(const ImFont* font, float size, const VisualLine& line, float left, float right,
             bool centred) {
  const float w = font->CalcTextSizeA(size, FLT_MAX, 0, line.text.c_str()).x;
  const float slack = std::max(0.0f, right - left - w);
  return left + (centred ? slack / 2 : line.right_to_left ? slack : 0.0f);
}

void draw_lines(ImDrawList* list, ImFont* font, float size, ImU32 color,
                const std::vector<VisualLine>& lines, float left, float right, float top,
                bool centred) {
  for (const VisualLine& line : lines) {
    list->AddText(font, size, ImVec2(line_x(font, size, line, left, right, centred), top), color,
                  line.text.c_str());
    top += size;
  }
}

namespace {
// Text with a right-to-left paragraph, line by line in visual order, each line centred or at its
// paragraph's start (the right for Hebrew and Arabic); as tall as ImGui's wrapped text.
void draw_visual_lines(ImFont* font, ImU32 color, const std::string& text, bool centred) {
  const float size = ImGui::GetFontSize(), width = ImGui::GetContentRegionAvail().x;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const std::vector<VisualLine> lines = visual_lines(text, font, size, width);
  draw_lines(ImGui::GetWindowDrawList(), font, size, color, lines, origin.x, origin.x + width,
             origin.y, centred);
  ImGui::Dummy(ImVec2(width, size * lines.size()));
}
}  // namespace

void wrapped_text(ImFont* font, ImU32 color, const std::string& text) {
  ImGui::PushFont(font);
  if (has_right_to_left(text)) {
    draw_visual_lines(font, color, text, false);
  } else {
    ImGui::PushStyleColor(ImGuiCol_Text, color);
    ImGui::TextWrapped("%s", text.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::PopFont();
}

float wrapped_text_height(ImFont* font, const std::string& text) {
  ImGui::PushFont(font);
  const float width = ImGui::GetContentRegionAvail().x;
  const float height =
      has_right_to_left(text)
          ? ImGui::GetFontSize() * visual_lines(text, font, ImGui::GetFontSize(), width).size()
          : ImGui::CalcTextSize(text.c_str(), nullptr, false, width).y;
  ImGui::PopFont();
  return height;
}

void centered_text(ImFont* font, ImU32 color, const std::string& text) {
  ImGui::PushFont(font);
  if (has_right_to_left(text)) {
    draw_visual_lines(font, color, text, true);
    ImGui::PopFont();
    return;
  }
  const float wrap = ImGui::GetContentRegionAvail().x;
  // A word wider than the line would be broken inside ("question / s", a title at a large text
  // size in a small window): the text is made smaller until its longest word fits.
  float widest = 0;
  for (std::size_t from = 0; from < text.size();) {
    const std::size_t end = std::min(text.find(' ', from), text.size());
    widest = std::max(widest, ImGui::CalcTextSize(text.data() + from, text.data() + end).x);
    from = end + 1;
  }
  if (widest > wrap && wrap > 0) ImGui::SetWindowFontScale(wrap / widest);
  const ImVec2 size = ImGui::CalcTextSize(text.c_str(), nullptr, false, wrap);
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + std::max(0.0f, (wrap - size.x) / 2));
  ImGui::PushStyleColor(ImGuiCol_Text, color);
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + size.x + 1);
  ImGui::TextUnformatted(text.c_str());
  ImGui::PopTextWrapPos();
  ImGui::PopStyleColor();
  ImGui::SetWindowFontScale(1.0f);
  ImGui::PopFont();
}

void draw_spinner(ImDrawList* list, ImVec2 centre, float radius, ImU32 color, double seconds) {
  const float start = static_cast<float>(std::fmod(seconds * 5.0, 2 * M_PI));
  list->PathArcTo(centre, radius, start, start + 4.5f, 40);
  list->PathStroke(color, 0, radius * 0.22f);
}

}  // namespace mimi
