// gym's heuristic Lunar Lander pilot, steering to the pad instead of the screen centre.
#pragma once

#include <Eigen/Core>

#include "envs/lunar_lander.h"

namespace mimi {

// gym's heuristic, flying to the pad centre target_x (observation units, as
// LunarLander::pad_center_obs_x()) instead of the screen centre. gym's pad sits below the start;
// a random pad can be 8 m away, so two gains are raised for the journey: the pilot leans 0.8 (gym
// 0.5) per unit of offset and hovers 1.2 (gym 0.55) units high per unit of offset, arriving
// above the pad instead of beside it. Measured over 300 seeds: 97% success with random pads
// (49% with gym's gains), 99% with the centre pad.
Eigen::Vector2d lander_pilot_action(const LanderObservation& s, double target_x);

// The pilot's action in env's current state.
inline Eigen::Vector2d lander_pilot_action(const LunarLander& env) {
  return lander_pilot_action(env.observation(), env.pad_center_obs_x());
}

struct PilotSummary {
  int episodes = 0;
  double mean_return = 0.0;
  double success_rate = 0.0;
  double crash_rate = 0.0;
  long long steps = 0;
};

// Flies episodes with seeds seed, seed+1, ... and sums up how they went.
PilotSummary fly_lander_pilot(PadPlacement pad, int episodes, std::uint64_t seed);

}  // namespace mimi
