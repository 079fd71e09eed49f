// mimi replay: a recorded session in the replay viewer, or rendered to a video without a display.
#include <spdlog/spdlog.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/episode_replay.h"
#include "app/gui/replay_app.h"
#include "app/video_export.h"

namespace mimi {

namespace {
struct ReplayCliOptions {
  ReplayAppOptions app;
  std::string video, episodes;
  int video_width = 960, video_height = 720;
  bool json = false, force = false;
};

int run_replay(const ReplayCliOptions& o) {
  if (o.video.empty()) {
    try {
      return run_replay_app(o.app);
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const UsageError*>(&e)) throw;
      throw UsageError(e.what());  // no display
    }
  }
  const ReplayIndex index = load_replay_index(o.app.recording);
  const int count = static_cast<int>(index.items.size());
  if (count == 0) throw UsageError(o.app.recording + " has no recorded episodes to export");
  std::vector<int> numbers;
  if (o.episodes.empty())
    for (int n = 1; n <= count; ++n) numbers.push_back(n);
  else
    numbers = parse_episode_list(o.episodes, count);
  const VideoReport r = export_replay_video(o.app.recording, index, numbers, o.video, o.video_width,
                                            o.video_height, o.force);
  nlohmann::json damaged = nlohmann::json::array();
  for (const DamagedEpisode& d : r.damaged) {
    spdlog::warn("episode {} cannot be shown: {}", d.number, d.why);
    damaged.push_back({{"episode", d.number}, {"why", d.why}});
  }
  nlohmann::json departed = nlohmann::json::array();
  for (const DepartedEpisode& d : r.departed) {
    spdlog::warn("episode {}: the re-simulation departs from the recorded states at step {}",
                 d.number, d.step);
    departed.push_back({{"episode", d.number}, {"step", d.step}});
  }
  for (const std::string& why : r.camera_problems)
    spdlog::warn("camera frames left out of the video: {}", why);
  print_report({{"video", o.video},
                {"episodes", r.episodes},
                {"frames", r.frames},
                {"camera_frames", r.camera_frames},
                {"camera_problems", r.camera_problems},
                {"fps", r.fps},
                {"damaged_episodes", damaged},
                {"departed_episodes", departed}},
               o.json);
  return 0;
}
}  // namespace

Subcommand add_replay_command(CLI::App& app) {
  auto o = std::make_shared<ReplayCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "replay", "Replay a recorded session in a window, or export it as a video");
  sub->add_option("recording", o->app.recording, "Recording (.sqlite)")->required();
  // The window's flags and the video's exclude each other: none is silently ignored.
  const std::vector<CLI::Option*> window = {
      sub->add_option("--episode", o->app.episode,
                      "Episode shown first (1-based, recording order)"),
      sub->add_option("--frame", o->app.frame, "Frame shown first")
          ->check(CLI::Range(0, 100000000)),
      sub->add_flag("--play", o->app.play, "Start playing"),
      sub->add_option("--speed", o->app.speed, "Playback speed: 0.25, 0.5, 1, 2, 4 or 8"),
      sub->add_option("--screenshot", o->app.screenshot, "Write a PNG of the window and exit"),
      sub->add_option("--after-frames", o->app.after_frames,
                      "Frames before the screenshot (default 30)")
          ->check(CLI::Range(1, 1000000)),
      sub->add_option("--display", o->app.display,
                      "The display the window opens on, numbered from 0 (default 0)")
          ->check(CLI::Range(0, 63))};
  CLI::Option* video =
      sub->add_option("--export-video", o->video, "Render to this .mp4 without a display");
  const std::vector<CLI::Option*> video_only = {
      sub->add_option("--episodes", o->episodes,
                      "With --export-video: episode numbers, e.g. 1,4,7-9 (default all)"),
      sub->add_option("--video-width", o->video_width, "Video width (default 960)")
          ->check(CLI::Range(160, 4096)),
      sub->add_option("--video-height", o->video_height, "Video height (default 720)")
          ->check(CLI::Range(120, 4096)),
      sub->add_flag("--force", o->force, "Replace an existing video (with --export-video)"),
      sub->add_flag("--json", o->json, "Print one JSON object on stdout (with --export-video)")};
  for (CLI::Option* flag : window) flag->excludes(video);
  for (CLI::Option* flag : video_only) flag->needs(video);
  return {sub, [o] { return run_replay(*o); }};
}

}  // namespace mimi
