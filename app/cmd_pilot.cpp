// mimi pilot: fly the scripted pilots (the physics parity check of the tasks).
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>

#include "app/cli_util.h"
#include "app/commands.h"
#include "envs/cursor_env.h"
#include "envs/lander_pilot.h"
#include "envs/rng.h"

namespace mimi {

namespace {
struct PilotOptions {
  std::string task = "lander";
  std::string pad = "random";
  int episodes = 100;
  std::uint64_t seed = 0;
  double aim_offset = 0.0;  // cursor: rad added to the aim at every step
  double aim_noise = 0.0;   // cursor: sd (rad) of Gaussian noise on the aim
  bool json = false;
};

struct CursorPilotSummary {
  PilotSummary summary;
  double mean_last_distance = 0.0;  // d_last, which carries weight 1 - p in the reward
};

// The cursor's pilot aims at the target: with no offset and no noise it is the oracle, whose mean
// return is the ground-truth reward of the paper's oracle line. An offset or noise shows how the
// reward judges an imperfect aim.
CursorPilotSummary fly_cursor_pilot(int episodes, std::uint64_t seed, double aim_offset,
                                    double aim_noise) {
  CursorPilotSummary out;
  out.summary.episodes = episodes;
  CursorEnv env;
  Rng aim(seed);
  int successes = 0;
  double total = 0.0, last_distance = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(seed + static_cast<std::uint64_t>(e));
    while (!env.done()) {
      const Eigen::Vector2d to_goal = env.goal() - env.position();
      const double angle =
          std::atan2(to_goal.y(), to_goal.x()) + aim_offset + aim_noise * aim.normal();
      env.step({std::cos(angle), std::sin(angle)});
    }
    total += cursor_episode_reward(env.step_distances(), env.config().max_steps);
    last_distance += env.step_distances().back();
    successes += env.success();
    out.summary.steps += env.steps();
  }
  out.summary.mean_return = total / episodes;
  out.summary.success_rate = static_cast<double>(successes) / episodes;
  out.mean_last_distance = last_distance / episodes;
  return out;
}
}  // namespace

Subcommand add_pilot_command(CLI::App& app) {
  auto opts = std::make_shared<PilotOptions>();
  CLI::App* sub = app.add_subcommand(
      "pilot",
      "Fly the scripted pilot: gym's heuristic on the lander, straight-to-target on the cursor");
  sub->add_option("--task", opts->task, "cursor or lander")
      ->check(CLI::IsMember({"cursor", "lander"}));
  auto* pad = sub->add_option("--pad", opts->pad, "Lander pad: center (gym) or random (the paper)")
                  ->check(CLI::IsMember({"center", "random"}));
  sub->add_option("--episodes", opts->episodes, "Number of episodes")
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--seed", opts->seed, "Seed of the first episode (then seed+1, ...)")
      ->check(kUnsigned64);
  auto* offset = sub->add_option("--aim-offset", opts->aim_offset,
                                 "Cursor: rad added to the pilot's aim (default 0)")
                     ->check(angle_range());
  auto* noise = sub->add_option("--aim-noise", opts->aim_noise,
                                "Cursor: sd (rad) of Gaussian noise on the aim, seeded by --seed")
                    ->check(finite_range(0.0, 10.0));
  sub->add_flag("--json", opts->json, "Print one JSON object on stdout");
  return {sub, [opts, offset, noise, pad] {
            if (opts->task != "cursor" && (offset->count() || noise->count()))
              throw UsageError("--aim-offset and --aim-noise are for --task cursor");
            if (opts->task != "lander" && pad->count())
              throw UsageError("--pad is for --task lander");
            const auto start = std::chrono::steady_clock::now();
            nlohmann::json report = {{"task", opts->task}};
            PilotSummary summary;
            if (opts->task == "cursor") {
              const CursorPilotSummary cursor =
                  fly_cursor_pilot(opts->episodes, opts->seed, opts->aim_offset, opts->aim_noise);
              summary = cursor.summary;
              report["aim_offset"] = opts->aim_offset;
              report["aim_noise"] = opts->aim_noise;
              report["mean_last_distance"] = cursor.mean_last_distance;
            } else {
              summary = fly_lander_pilot(
                  opts->pad == "center" ? PadPlacement::kCenter : PadPlacement::kRandom,
                  opts->episodes, opts->seed);
            }
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            report["episodes"] = summary.episodes;
            report["mean_return"] = summary.mean_return;
            report["success_rate"] = summary.success_rate;
            report["crash_rate"] = summary.crash_rate;
            report["steps"] = summary.steps;
            report["steps_per_second"] = summary.steps / std::max(seconds, 1e-9);
            print_report(report, opts->json);
            return 0;
          }};
}

}  // namespace mimi
