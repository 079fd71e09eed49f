// The study app's window in this process, on a private Xvfb: what its ImGui sees of the keys.
#include "app/gui/gui_window.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "app/gui/display_watch.h"
#include "support/virtual_display.h"

namespace mimi {
namespace {

// DISPLAY set for this process while it lives, then as it was.
struct DisplayVariable {
  explicit DisplayVariable(const std::string& name) {
    if (const char* old = std::getenv("DISPLAY")) saved = old;
    had = std::getenv("DISPLAY") != nullptr;
    ::setenv("DISPLAY", name.c_str(), 1);
  }
  ~DisplayVariable() {
    if (had)
      ::setenv("DISPLAY", saved.c_str(), 1);
    else
      ::unsetenv("DISPLAY");
  }
  std::string saved;
  bool had = false;
};

SDL_Event key(Uint32 type, SDL_Scancode code) {
  SDL_Event e{};
  e.type = type;
  e.key.keysym.scancode = code;
  e.key.keysym.sym = SDL_GetKeyFromScancode(code);
  return e;
}

// In an answer written right to left, Left moves the caret left as drawn: ImGui, which moves it
// in reading order, is given Right. A key pressed so is released so, whatever came between.
TEST(GuiWindow, MirroredArrowKeysReachImGuiSwappedAndAreReleasedAsPressed) {
  testing::VirtualDisplay display;
  if (!display.ok()) GTEST_SKIP() << "no virtual display: " << display.problem();
  const DisplayVariable variable(display.name());
  GuiWindow window("keys", 640, 480);
  const ImGuiIO& io = ImGui::GetIO();

  window.process_event(key(SDL_KEYDOWN, SDL_SCANCODE_LEFT));  // not mirrored: as it is
  EXPECT_TRUE(io.KeysDown[SDL_SCANCODE_LEFT]);
  window.process_event(key(SDL_KEYUP, SDL_SCANCODE_LEFT));
  EXPECT_FALSE(io.KeysDown[SDL_SCANCODE_LEFT]);

  window.mirror_arrow_keys(true);
  window.process_event(key(SDL_KEYDOWN, SDL_SCANCODE_LEFT));
  EXPECT_TRUE(io.KeysDown[SDL_SCANCODE_RIGHT]);
  EXPECT_FALSE(io.KeysDown[SDL_SCANCODE_LEFT]);
  window.process_event(key(SDL_KEYDOWN, SDL_SCANCODE_RIGHT));
  EXPECT_TRUE(io.KeysDown[SDL_SCANCODE_LEFT]);
  window.process_event(key(SDL_KEYDOWN, SDL_SCANCODE_HOME));  // other keys as they are
  EXPECT_TRUE(io.KeysDown[SDL_SCANCODE_HOME]);

  // The field lost the keyboard while both were held: each is released as it was pressed, so
  // neither stays down in ImGui.
  window.mirror_arrow_keys(false);
  window.process_event(key(SDL_KEYUP, SDL_SCANCODE_LEFT));
  window.process_event(key(SDL_KEYUP, SDL_SCANCODE_RIGHT));
  EXPECT_FALSE(io.KeysDown[SDL_SCANCODE_LEFT]);
  EXPECT_FALSE(io.KeysDown[SDL_SCANCODE_RIGHT]);
  window.process_event(key(SDL_KEYDOWN, SDL_SCANCODE_RIGHT));  // and the next press as it is
  EXPECT_TRUE(io.KeysDown[SDL_SCANCODE_RIGHT]);
}

// Xvfb runs no window manager, as many study machines do: SDL's fullscreen left the window as it
// was while ImGui drew for the whole display (the dashboard's buttons off the window, clicks
// landing elsewhere). Fullscreen there is the window over the display, and F11 again undoes it.
TEST(GuiWindow, FullscreenWithoutAWindowManagerFillsTheDisplay) {
  testing::VirtualDisplay display(1920, 1200);
  if (!display.ok()) GTEST_SKIP() << "no virtual display: " << display.problem();
  const DisplayVariable variable(display.name());
  GuiWindow window("fullscreen", 1280, 800);
  ASSERT_FALSE(has_window_manager(window.sdl()));
  const auto drawn_for = [&] {
    window.poll_events([](const SDL_Event&) {});
    window.begin_frame();
    const ImVec2 size = ImGui::GetIO().DisplaySize;
    window.end_frame();
    return std::vector<int>{static_cast<int>(size.x), static_cast<int>(size.y)};
  };
  window.set_fullscreen(true);
  SDL_Rect r = window_rect(window.sdl());
  EXPECT_EQ(std::vector<int>({r.x, r.y, r.w, r.h}), std::vector<int>({0, 0, 1920, 1200}));
  EXPECT_EQ(drawn_for(), std::vector<int>({1920, 1200}));
  window.set_fullscreen(false);
  r = window_rect(window.sdl());
  EXPECT_EQ(std::vector<int>({r.w, r.h}), std::vector<int>({1280, 800}));
  EXPECT_EQ(drawn_for(), std::vector<int>({1280, 800}));
}

// The setup screen's list of displays names one switched off (SDL still lists it).
TEST(GuiWindow, TheDisplayListSaysWhichDisplayShowsNoPicture) {
  const auto dir = std::filesystem::temp_directory_path() / "mimi_test_display_names";
  std::filesystem::create_directories(dir);
  const testing::VirtualDisplay display = testing::VirtualDisplay::two_monitors(dir);
  if (!display.ok()) GTEST_SKIP() << "no two-monitor display: " << display.problem();
  const DisplayVariable variable(display.name());
  GuiWindow window("displays", 640, 480);
  std::vector<std::string> names = display_names(window.sdl());
  ASSERT_EQ(names.size(), 2u);
  EXPECT_EQ(names[1], "1: DUMMY1, 1024x768 at 1024,0");
  ASSERT_EQ(std::system((display.env() + "xrandr --output DUMMY1 --off").c_str()), 0);
  names = display_names(window.sdl());
  ASSERT_EQ(names.size(), 2u);
  EXPECT_EQ(names[0], "0: DUMMY0, 1024x768 at 0,0");
  EXPECT_EQ(names[1], "1: DUMMY1, 1024x768 at 1024,0 (no picture: switched off or unplugged)");
  // Lit again in another mode, which SDL does not hear of: the list gives the monitor's size,
  // and a window moved to it fits it.
  ASSERT_EQ(std::system((display.env() + "xrandr --addmode DUMMY1 800x600").c_str()), 0);
  ASSERT_EQ(
      std::system((display.env() + "xrandr --output DUMMY1 --mode 800x600 --pos 1024x0").c_str()),
      0);
  const std::string changed = "1: DUMMY1, 800x600 at 1024,0";
  for (int i = 0; i < 30 && names[1] != changed; ++i) {  // the server takes a moment to tell
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    names = display_names(window.sdl());
  }
  EXPECT_EQ(names[1], changed);
  window.move_to_display(1);
  window.set_fullscreen(true);
  const SDL_Rect r = window_rect(window.sdl());
  EXPECT_EQ(std::vector<int>({r.x, r.y, r.w, r.h}), std::vector<int>({1024, 0, 800, 600}));
}

// A window shows while its centre is on a lit monitor: two side by side, then the right one dark.
TEST(DisplayWatch, AWindowShowsWhileItsCentreIsOnALitMonitor) {
  const std::vector<SDL_Rect> both = {{0, 0, 1024, 768}, {1024, 0, 1024, 768}};
  const std::vector<SDL_Rect> left = {{0, 0, 1024, 768}};
  const SDL_Rect on_right{1024, 0, 1024, 768}, straddling{600, 100, 800, 600};
  EXPECT_TRUE(shown_on_a_monitor(on_right, both));
  EXPECT_FALSE(shown_on_a_monitor(on_right, left));
  EXPECT_TRUE(shown_on_a_monitor(straddling, left));  // its centre (1000, 400) is still lit
  EXPECT_FALSE(shown_on_a_monitor(on_right, {}));
  // The monitor under it, the one a fullscreen window is fitted to.
  const std::optional<SDL_Rect> under = monitor_under(on_right, both);
  ASSERT_TRUE(under.has_value());
  EXPECT_TRUE(SDL_RectEquals(&*under, &both[1]));
  EXPECT_FALSE(monitor_under(on_right, left).has_value());
}

}  // namespace
}  // namespace mimi
