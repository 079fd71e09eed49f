#include "app/gui/display_watch.h"

#include <SDL2/SDL_syswm.h>
#include <X11/Xatom.h>
#include <X11/Xlib.h>
#include <X11/extensions/Xrandr.h>

namespace mimi {

std::optional<std::vector<SDL_Rect>> lit_monitors(SDL_Window* window) {
  SDL_SysWMinfo info;
  SDL_VERSION(&info.version);
  if (!SDL_GetWindowWMInfo(window, &info) || info.subsystem != SDL_SYSWM_X11) return std::nullopt;
  Display* x = info.info.x11.display;
  int event_base = 0, error_base = 0;
  if (!XRRQueryExtension(x, &event_base, &error_base)) return std::nullopt;
  // The server's current configuration, without probing the outputs: cheap enough to ask often.
  XRRScreenResources* res = XRRGetScreenResourcesCurrent(x, DefaultRootWindow(x));
  if (!res) return std::nullopt;
  std::vector<SDL_Rect> lit;
  for (int i = 0; i < res->ncrtc; ++i) {
    XRRCrtcInfo* crtc = XRRGetCrtcInfo(x, res, res->crtcs[i]);
    if (!crtc) continue;
    if (crtc->mode != None && crtc->noutput > 0 && crtc->width > 0 && crtc->height > 0)
      lit.push_back(
          {crtc->x, crtc->y, static_cast<int>(crtc->width), static_cast<int>(crtc->height)});
    XRRFreeCrtcInfo(crtc);
  }
  XRRFreeScreenResources(res);
  return lit;
}

bool has_window_manager(SDL_Window* window) {
  SDL_SysWMinfo info;
  SDL_VERSION(&info.version);
  if (!SDL_GetWindowWMInfo(window, &info) || info.subsystem != SDL_SYSWM_X11) return true;
  Display* x = info.info.x11.display;
  const Atom check = XInternAtom(x, "_NET_SUPPORTING_WM_CHECK", True);
  if (check == None) return false;
  Atom type = None;
  int format = 0;
  unsigned long items = 0, left = 0;
  unsigned char* data = nullptr;
  const bool named = XGetWindowProperty(x, DefaultRootWindow(x), check, 0, 1, False, XA_WINDOW,
                                        &type, &format, &items, &left, &data) == Success &&
                     type == XA_WINDOW && items == 1;
  if (data) XFree(data);
  return named;
}

bool display_is_lit(SDL_Window* any, int display) {
  return display_is_lit(lit_monitors(any), display);
}

bool display_is_lit(const std::optional<std::vector<SDL_Rect>>& lit, int display) {
  SDL_Rect bounds;
  if (!lit || lit->empty() || SDL_GetDisplayBounds(display, &bounds) != 0) return true;
  return shown_on_a_monitor(bounds, *lit);
}

SDL_Rect display_bounds_now(const std::optional<std::vector<SDL_Rect>>& lit, int display) {
  SDL_Rect bounds{};
  if (SDL_GetDisplayBounds(display, &bounds) != 0) return SDL_Rect{};
  if (!lit) return bounds;
  return monitor_under(bounds, *lit).value_or(bounds);
}

bool shown_on_a_monitor(const SDL_Rect& window, const std::vector<SDL_Rect>& monitors) {
  return monitor_under(window, monitors).has_value();
}

std::optional<SDL_Rect> monitor_under(const SDL_Rect& window,
                                      const std::vector<SDL_Rect>& monitors) {
  const SDL_Point centre{window.x + window.w / 2, window.y + window.h / 2};
  for (const SDL_Rect& m : monitors)
    if (SDL_PointInRect(&centre, &m)) return m;
  return std::nullopt;
}

SDL_Rect window_rect(SDL_Window* window) {
  SDL_Rect r{0, 0, 0, 0};
  SDL_GetWindowPosition(window, &r.x, &r.y);
  SDL_GetWindowSize(window, &r.w, &r.h);
  return r;
}

}  // namespace mimi
