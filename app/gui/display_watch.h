// Whether the participant's window still shows on a monitor. Under X11 SDL 2.26 hears of a monitor
// plugged in, but not of one switched off or of a mode change: it keeps each display as it first
// saw it, and the window stays where it was, on no monitor or on part of one. So this asks the X
// server's RandR which monitors are lit now. Under another video driver (Wayland, say) it cannot
// tell, and reports the window as shown.
#pragma once

#include <SDL2/SDL.h>

#include <optional>
#include <vector>

namespace mimi {

// The lit monitors of the window's X display (desktop pixels), or nullopt when they cannot be
// asked for (not X11, no RandR). Empty when none is lit now, and also from a server that never
// lists any (a headless or remote one, Xvfb): only a list that had monitors tells.
std::optional<std::vector<SDL_Rect>> lit_monitors(SDL_Window* window);

// Whether SDL's display (found at start: SDL 2.26 keeps a monitor switched off since) is lit now;
// true when RandR cannot tell. `any` is a window of the app, for its X display.
bool display_is_lit(SDL_Window* any, int display);
// The same against monitors as lit_monitors gave them (one RandR query for many displays).
bool display_is_lit(const std::optional<std::vector<SDL_Rect>>& lit, int display);

// SDL's display as the monitor shows it now: SDL 2.26 keeps the size it first saw, so after a
// mode change this is the lit monitor under the centre of SDL's rectangle. SDL's own rectangle
// when RandR cannot tell or the display is dark; empty for no such display.
SDL_Rect display_bounds_now(const std::optional<std::vector<SDL_Rect>>& lit, int display);

// True unless the centre of the window's rectangle lies on none of the monitors.
bool shown_on_a_monitor(const SDL_Rect& window, const std::vector<SDL_Rect>& monitors);
// The monitor under the centre of the window's rectangle, if one is.
std::optional<SDL_Rect> monitor_under(const SDL_Rect& window,
                                      const std::vector<SDL_Rect>& monitors);

// Whether a window manager runs on the window's X display (it names itself on the root window,
// _NET_SUPPORTING_WM_CHECK). Without one X11 never resizes a window asked to go fullscreen, while
// SDL reports it at the display's size. True under another video driver (Wayland's compositor).
bool has_window_manager(SDL_Window* window);

// The window's rectangle on the desktop.
SDL_Rect window_rect(SDL_Window* window);

}  // namespace mimi
