// mimi render: one frame of a task, drawn headless to a PNG.
#include <spdlog/spdlog.h>

#include <cctype>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/scene_raster.h"
#include "envs/cursor_env.h"
#include "envs/lander_pilot.h"

namespace mimi {

namespace {
struct RenderOptions {
  std::string task = "lander";
  std::uint64_t seed = 0;
  int steps = 0;
  std::string out;
  int width = 600;
  int height = 400;
};

Scene cursor_frame(const RenderOptions& o, int* steps_taken) {
  CursorEnv env;
  env.reset(o.seed);
  Eigen::Vector2d command = Eigen::Vector2d::Zero();
  while (env.steps() < o.steps && !env.done()) {
    command = (env.goal() - env.position()).normalized();
    env.step(command);
  }
  *steps_taken = env.steps();
  return env.scene(command, command);
}

Scene lander_frame(const RenderOptions& o, int* steps_taken) {
  LunarLander env(LanderConfig{PadPlacement::kRandom, 500});
  env.reset(o.seed);
  while (env.steps() < o.steps && !env.done()) env.step(lander_pilot_action(env));
  *steps_taken = env.steps();
  return env.scene();
}
}  // namespace

Subcommand add_render_command(CLI::App& app) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* sub = app.add_subcommand(
      "render",
      "Write the frame after N steps of the pilot (lander) or a straight-to-target cursor");
  sub->add_option("--task", opts->task, "cursor or lander")
      ->check(CLI::IsMember({"cursor", "lander"}));
  sub->add_option("--seed", opts->seed, "Episode seed")->check(kUnsigned64);
  sub->add_option("--steps", opts->steps, "Steps to take before the frame")
      ->check(CLI::Range(0, 100000));
  sub->add_option("--out", opts->out, "Output image (.png)")->required();
  sub->add_option("--width", opts->width, "Image width in pixels")->check(CLI::Range(16, 8192));
  sub->add_option("--height", opts->height, "Image height in pixels")->check(CLI::Range(16, 8192));
  return {sub, [opts] {
            std::string extension = std::filesystem::path(opts->out).extension().string();
            for (char& c : extension) c = static_cast<char>(std::tolower(c));
            if (opts->out.size() < 5 || extension != ".png")
              throw UsageError("--out must name a .png file, got '" + opts->out + "'");
            int steps_taken = 0;
            const Scene scene = opts->task == "cursor" ? cursor_frame(*opts, &steps_taken)
                                                       : lander_frame(*opts, &steps_taken);
            if (steps_taken < opts->steps)
              spdlog::info("episode ended after {} steps; rendering its last frame", steps_taken);
            std::vector<unsigned char> png;
            cv::imencode(".png", rasterize_scene(scene, opts->width, opts->height), png);
            write_file_atomically(opts->out, std::string(png.begin(), png.end()));
            spdlog::info("wrote {} ({} after {} steps, seed {})", opts->out, opts->task,
                         steps_taken, opts->seed);
            return 0;
          }};
}

}  // namespace mimi
