#include "support/window_close.h"

#include <X11/Xlib.h>

#include <cstdlib>

namespace mimi::testing {

bool request_window_close(const std::string& display, const std::string& window) {
  char* end = nullptr;
  const unsigned long id = std::strtoul(window.c_str(), &end, 10);
  if (end == window.c_str() || id == 0) return false;
  ::Display* d = XOpenDisplay(display.c_str());
  if (!d) return false;
  XEvent e{};
  e.xclient.type = ClientMessage;
  e.xclient.window = id;
  e.xclient.message_type = XInternAtom(d, "WM_PROTOCOLS", False);
  e.xclient.format = 32;
  e.xclient.data.l[0] = static_cast<long>(XInternAtom(d, "WM_DELETE_WINDOW", False));
  e.xclient.data.l[1] = CurrentTime;
  const bool sent = XSendEvent(d, id, False, NoEventMask, &e) != 0;
  XFlush(d);
  XCloseDisplay(d);
  return sent;
}

}  // namespace mimi::testing
