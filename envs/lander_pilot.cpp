#include "envs/lander_pilot.h"

#include <algorithm>
#include <cmath>

namespace mimi {

Eigen::Vector2d lander_pilot_action(const LanderObservation& s, double target_x) {
  constexpr double kLean = 0.8, kHover = 1.2;
  const double dx = s[0] - target_x;
  // Lean towards the pad, hover higher the farther away it is.
  const double angle_target = std::clamp(dx * kLean + s[2] * 1.0, -0.4, 0.4);
  const double hover_target = kHover * std::abs(dx);
  double angle_todo = (angle_target - s[4]) * 0.5 - s[5] * 1.0;
  double hover_todo = (hover_target - s[1]) * 0.5 - s[3] * 0.5;
  if (s[6] > 0 || s[7] > 0) {  // legs down: only slow the descent
    angle_todo = 0;
    hover_todo = -s[3] * 0.5;
  }
  return Eigen::Vector2d(hover_todo * 20 - 1, -angle_todo * 20).cwiseMax(-1.0).cwiseMin(1.0);
}

PilotSummary fly_lander_pilot(PadPlacement pad, int episodes, std::uint64_t seed) {
  PilotSummary out;
  out.episodes = episodes;
  LunarLander env(LanderConfig{pad, 500});
  int successes = 0, crashes = 0;
  double total = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(seed + static_cast<std::uint64_t>(e));
    LanderStep step;
    while (!env.done()) step = env.step(lander_pilot_action(env));
    total += env.total_reward();
    successes += step.success;
    crashes += step.crashed;
    out.steps += env.steps();
  }
  if (episodes > 0) {
    out.mean_return = total / episodes;
    out.success_rate = static_cast<double>(successes) / episodes;
    out.crash_rate = static_cast<double>(crashes) / episodes;
  }
  return out;
}

}  // namespace mimi
