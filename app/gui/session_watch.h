// What the render loop watches of a running session each frame, and records when it changes: the
// participant's monitor (lit, and filled by a fullscreen window), the UDP command stream, and the
// frame times.
#pragma once

#include "app/gui/dashboard.h"
#include "app/gui/gui_window.h"
#include "app/gui/running_session.h"
#include "app/gui/session_link.h"

namespace mimi {

// Pauses the session when the participant's window is left on no lit monitor (a cable pulled, a
// monitor switched off, the desktop's only one included: the participant no longer sees the task)
// and records when it is lost and found again; fits a fullscreen window to a monitor that no
// longer matches it. The experimenter resumes once the participant sees the task again. Asks
// RandR twice a second (now: the app's clock, in seconds).
void watch_display(RunningSession& r, const LiveView& view, GuiWindow& window, double now);

// Follows the udp stream: records the first datagram it could not read, the first sign of two
// programs streaming at once, and when it falls silent during an episode (no command for over a
// second, or none yet) and comes back; and says so on the dashboard.
void watch_stream(RunningSession& r, const LiveView& view, Dashboard& dash);

// Posts the frame times since the last post into the session's events.
void post_frame_times(RunningSession& r, const FrameStats& frames);

}  // namespace mimi
