#include "app/gui/session_watch.h"

#include <SDL.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "app/gui/display_watch.h"

namespace mimi {

namespace {

bool same_rect(const std::optional<SDL_Rect>& a, const SDL_Rect& b) {
  return a && SDL_RectEquals(&*a, &b);
}

// A fullscreen participant's window that does not fill the monitor under it (that monitor was
// replaced by another, or its mode changed: SDL keeps the window as it was, with part of the task
// off the screen or part of the screen bare) is fitted to it, once the same misfit is seen twice
// in a row (a window going fullscreen takes a moment), and once per monitor (a window manager
// that sizes the window its own way is not fought).
void fit_to_monitor(RunningSession& r, GuiWindow& window, const SDL_Rect& rect,
                    const std::optional<SDL_Rect>& under) {
  const bool misfit = under && window.fullscreen() && !SDL_RectEquals(&rect, &*under);
  if (!misfit) {
    r.misfit.reset();
    return;
  }
  const bool seen_before = same_rect(r.misfit, *under);
  r.misfit = under;
  if (!seen_before || same_rect(r.fitted_to, *under)) return;
  r.fitted_to = under;
  window.move_to_monitor(*under);
  spdlog::info("the participant's monitor is now {}x{} at {},{}: the screen was fitted to it",
               under->w, under->h, under->x, under->y);
  r.session->post_event("screen_fitted",
                        nlohmann::json({{"monitor", {under->x, under->y, under->w, under->h}},
                                        {"window", {rect.x, rect.y, rect.w, rect.h}}})
                            .dump());
}

}  // namespace

void watch_display(RunningSession& r, const LiveView& view, GuiWindow& window, double now) {
  if (view.ended || now < r.display_checked_at + 0.5) return;
  r.display_checked_at = now;
  const std::optional<std::vector<SDL_Rect>> monitors = lit_monitors(window.sdl());
  if (!monitors || (monitors->empty() && !r.monitors_listed)) return;
  r.monitors_listed = true;
  r.monitors = *monitors;
  const SDL_Rect rect = window_rect(window.sdl());
  const std::optional<SDL_Rect> under = monitor_under(rect, *monitors);
  fit_to_monitor(r, window, rect, under);
  const bool shown = under.has_value();
  if (shown != r.display_lost) return;
  r.display_lost = !shown;
  const std::string detail =
      nlohmann::json({{"window", {rect.x, rect.y, rect.w, rect.h}}, {"monitors", monitors->size()}})
          .dump();
  if (r.display_lost) {
    spdlog::warn("the participant's window is on no lit monitor: the session is paused");
    r.session->post_event("display_lost", detail);
    if (!r.session->paused()) r.session->set_paused(true, PausedBy::kDisplay);
  } else {
    spdlog::info("the participant's window is on a lit monitor again");
    r.session->post_event("display_found", detail);
  }
}

void watch_stream(RunningSession& r, const LiveView& view, Dashboard& dash) {
  const UdpStreamStatus s = r.udp->status();
  if (s.ignored > 0 && !r.stream_ignored_reported) {
    spdlog::warn("UDP {}: {} (such datagrams are ignored)", r.udp->address(), s.first_problem);
    r.session->post_event("stream_ignored", nlohmann::json({{"problem", s.first_problem}}).dump());
    r.stream_ignored_reported = true;
  }
  // The lander's interface expects finger distances normalised to [-1, 1]: a decoder sending
  // another scale (pixels, 0..255) saturates the thrusters, which it should hear of at once.
  const bool lander = r.session->setup().config.task == "lander";
  if (lander && s.beyond_unit > 0 && !r.stream_range_reported) {
    spdlog::warn(
        "UDP {}: a command has a value outside [-1, 1], the range the lander's interface "
        "expects (is the decoder's output scaled?)",
        r.udp->address());
    r.session->post_event("stream_out_of_range", nlohmann::json({{"received", s.received}}).dump());
    r.stream_range_reported = true;
  }
  if (s.foreign > 0 && !r.stream_foreign_reported) {
    spdlog::warn("UDP {}: {} sends commands too; only {}'s are taken", r.udp->address(),
                 s.foreign_sender, r.udp->only_from());
    r.session->post_event("stream_foreign", nlohmann::json({{"sender", s.foreign_sender}}).dump());
    r.stream_foreign_reported = true;
  }
  if (s.interleaved > 0 && !r.stream_interleaving_reported) {
    spdlog::warn("UDP {}: two programs are sending commands at once ({}): stop one",
                 r.udp->address(), s.interleaving);
    r.session->post_event("stream_interleaved",
                          nlohmann::json({{"senders", s.interleaving}}).dump());
    r.stream_interleaving_reported = true;
  }
  const bool silent = s.seconds_since_last < 0 || s.seconds_since_last > 1.0;
  const bool in_episode = view.started && !view.ended && !r.session->paused() &&
                          view.progress.stage == SessionStage::kEpisode;
  if (silent && in_episode && !r.stream_lost) {
    spdlog::warn("UDP {}: {}", r.udp->address(),
                 s.received ? "no command for over a second" : "no command yet");
    r.session->post_event("stream_lost", nlohmann::json({{"received", s.received}}).dump());
    r.stream_lost = true;
  } else if (r.stream_lost && !silent) {
    spdlog::info("UDP {}: commands again", r.udp->address());
    r.session->post_event("stream_found", nlohmann::json({{"received", s.received}}).dump());
    r.stream_lost = false;
  }
  // Two senders at once is a warning while it goes on (within the last 2 s), then a count.
  const bool interleaving_now = s.interleaved > 0 && s.seconds_since_interleaved < 2;
  dash.input_warning = r.stream_lost || interleaving_now;
  dash.input_status = fmt::format(
      "Commands: UDP {}{}, {} received{}", r.udp->address(),
      r.udp->only_from().empty() ? "" : " (from " + r.udp->only_from() + " alone)", s.received,
      s.received ? fmt::format(", {:.0f} a second (the last from {}, {:.0f} ms ago)", s.per_second,
                               s.sender, 1000 * s.seconds_since_last)
                 : "");
  if (s.ignored)
    dash.input_status += fmt::format("; {} ignored, the last: {}", s.ignored, s.last_problem);
  if (lander && s.beyond_unit)
    dash.input_status += fmt::format("; {} outside [-1, 1]", s.beyond_unit);
  if (s.foreign)
    dash.input_status += fmt::format("; {} from other senders ignored (the last from {})",
                                     s.foreign, s.foreign_sender);
  if (interleaving_now)
    dash.input_status += fmt::format("; two programs are sending at once ({})", s.interleaving);
  else if (s.interleaved)
    dash.input_status += fmt::format(
        "; two programs sent at once {} time{}, the last {:.0f} s ago ({})", s.interleaved,
        s.interleaved == 1 ? "" : "s", s.seconds_since_interleaved, s.interleaving);
}

void post_frame_times(RunningSession& r, const FrameStats& frames) {
  const auto& all = frames.intervals_ms;
  if (static_cast<int>(all.size()) <= r.frames_posted) return;
  const FrameStats recent = frames.since(r.frames_posted);
  r.frames_posted = static_cast<int>(all.size());
  r.session->post_event("frame_times", recent.summary().dump());
}

}  // namespace mimi
