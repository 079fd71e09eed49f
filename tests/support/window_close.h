// Closing a window as its close button does under a window manager, for the display's tests
// (Xvfb runs none, and xdotool's windowclose destroys the window instead of asking it).
#pragma once

#include <string>

namespace mimi::testing {

// Sends the X window `window` (an id, as xdotool prints it) on `display` the WM_DELETE_WINDOW
// request; false if the display cannot be opened or the id is not one.
bool request_window_close(const std::string& display, const std::string& window);

}  // namespace mimi::testing
