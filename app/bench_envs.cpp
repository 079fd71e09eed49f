// mimi bench envs: single-thread steps per second of each task.
#include <chrono>

#include "app/commands.h"
#include "envs/cursor_env.h"
#include "envs/lander_pilot.h"
#include "envs/rng.h"

namespace mimi {

namespace {
using Clock = std::chrono::steady_clock;

// Runs whole episodes for at least min_seconds; returns steps per second (resets included).
template <typename RunEpisode>
double steps_per_second(RunEpisode run_episode, double min_seconds) {
  const auto start = Clock::now();
  long long steps = 0;
  double seconds = 0.0;
  for (std::uint64_t seed = 0; seconds < min_seconds; ++seed) {
    steps += run_episode(seed);
    seconds = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return steps / seconds;
}
}  // namespace

nlohmann::json bench_envs() {
  // Cursor: random unit commands, so episodes run the full 300 steps with boundary refusals.
  CursorEnv cursor;
  Rng rng(1);
  const double cursor_sps = steps_per_second(
      [&](std::uint64_t seed) {
        cursor.reset(seed);
        while (!cursor.done()) cursor.step({rng.uniform(-1, 1), rng.uniform(-1, 1)});
        return cursor.steps();
      },
      1.0);
  // Lander: the heuristic pilot with random pads, contacts and landings included.
  LunarLander lander(LanderConfig{PadPlacement::kRandom, 500});
  const double lander_sps = steps_per_second(
      [&](std::uint64_t seed) {
        lander.reset(seed);
        while (!lander.done()) lander.step(lander_pilot_action(lander));
        return lander.steps();
      },
      2.0);
  return {{"cursor_steps_per_second", cursor_sps}, {"lander_steps_per_second", lander_sps}};
}

}  // namespace mimi
