// mimi pilot: fly the scripted pilots (the physics parity check of the tasks).
#include <chrono>
#include <memory>
#include <numbers>

#include "app/cli_util.h"
#include "app/commands.h"
#include "envs/cursor_env.h"
#include "envs/lander_pilot.h"

namespace mimi {

namespace {
struct PilotOptions {
  std::string task = "lander";
  std::string pad = "random";
  int episodes = 100;
  std::uint64_t seed = 0;
  bool json = false;
};

// The cursor's pilot is the oracle: straight to the target. Its mean return is the ground-truth
// reward (the paper's oracle line).
PilotSummary fly_cursor_oracle(int episodes, std::uint64_t seed) {
  PilotSummary out;
  out.episodes = episodes;
  CursorEnv env;
  int successes = 0;
  double total = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(seed + static_cast<std::uint64_t>(e));
    while (!env.done()) env.step(env.goal() - env.position());
    total += cursor_episode_reward(env.step_distances(), env.config().max_steps);
    successes += env.success();
    out.steps += env.steps();
  }
  out.mean_return = total / episodes;
  out.success_rate = static_cast<double>(successes) / episodes;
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
  sub->add_option("--pad", opts->pad, "Lander pad: center (gym) or random (the paper)")
      ->check(CLI::IsMember({"center", "random"}));
  sub->add_option("--episodes", opts->episodes, "Number of episodes")
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--seed", opts->seed, "Seed of the first episode (then seed+1, ...)")
      ->check(kNonNegativeInteger);
  sub->add_flag("--json", opts->json, "Print one JSON object on stdout");
  return {sub, [opts] {
            const auto start = std::chrono::steady_clock::now();
            const PilotSummary summary =
                opts->task == "cursor"
                    ? fly_cursor_oracle(opts->episodes, opts->seed)
                    : fly_lander_pilot(
                          opts->pad == "center" ? PadPlacement::kCenter : PadPlacement::kRandom,
                          opts->episodes, opts->seed);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            print_report({{"task", opts->task},
                          {"episodes", summary.episodes},
                          {"mean_return", summary.mean_return},
                          {"success_rate", summary.success_rate},
                          {"crash_rate", summary.crash_rate},
                          {"steps", summary.steps},
                          {"steps_per_second", summary.steps / std::max(seconds, 1e-9)}},
                         opts->json);
            return 0;
          }};
}

}  // namespace mimi
