// Simulated cursor users: goal-directed people who partly adapt to a rotated mouse.
//
// The adaptive model. The user wants to move straight to the target (direction a*). They hold a
// belief b of how the interface rotates their hand, and move the mouse along R(-b) a*, so that
// with b = theta the cursor goes where they want. Their belief starts at their intuitive
// rotation phi and learns from what they see: after each step that moved the cursor, the angle
// e between the motion and the direction they meant pulls b by rate * e (rate is small, so
// adapting to a new rotation takes episodes, not steps). Between episodes part of the learnt
// offset fades (retention < 1): people drift back to their habits. A mirror-inverted mapping is
// easy to see through: while the recent error stays near pi, the user may flip the belief by pi
// at once (flip_chance per step), and remembers the flip across episodes; a 90-degree mapping
// gets no such shortcut. An offset learnt past a quarter turn is read against the other habit
// (inverted toggles, the belief stays), so the fading pulls toward the nearer of the two: without
// this, a user whose offset had grown past a quarter turn kept fading back to the far habit and
// could never find an inverted mapping again. So b = phi + (inverted ? pi : 0) + offset,
// |offset| <= pi/2.
// Frustration shows as noise: the angular noise and the chance of an exploratory random
// command both grow with the mismatch the user feels (the running mean of the observed error).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "envs/cursor_env.h"
#include "envs/rng.h"

namespace mimi {

struct CursorUserProfile {
  std::string name = "adaptive";
  bool goal_directed = true;     // false: random commands (the MI should be near 0)
  bool knows_interface = false;  // true: the oracle, always straight to the target
  double rate = 0.004;           // belief update per step, fraction of the observed error
  double retention = 0.5;        // fraction of the learnt offset kept from one episode to the next
  double flip_chance = 0.06;     // per step, while the recent error is near pi
  double noise_base = 0.15;      // angular noise sd (rad) with a matching belief
  double noise_per_mismatch = 0.35;    // extra sd per radian of mismatch
  double explore_base = 0.02;          // chance of a random command with a matching belief
  double explore_per_mismatch = 0.15;  // extra chance per radian of mismatch
};

// Profiles: adaptive (default), novice (slow, noisy), expert (fast, steady), random, oracle.
// Throws std::invalid_argument for an unknown name.
CursorUserProfile cursor_user_profile(const std::string& name);

class CursorUser {
 public:
  CursorUser(CursorUserProfile profile, double intuitive_angle, std::uint64_t seed);

  // Called at the start of each episode (the fading of what was learnt happens here).
  void begin_episode();
  // The unit mouse command for the env's current state. theta is the true rotation: only the
  // oracle profile reads it.
  Eigen::Vector2d command(const CursorEnv& env, double theta);
  // What the user saw after the last command: the cursor moved from before to after.
  void observe(const Eigen::Vector2d& before, const Eigen::Vector2d& after);

  double belief() const { return belief_; }
  // The mismatch the user feels, in [0, pi].
  double felt_mismatch() const;
  const CursorUserProfile& profile() const { return profile_; }

  // The learnt state and the generator, for resuming exactly (the profile is not included).
  nlohmann::json save() const;
  void load(const nlohmann::json& state);

 private:
  CursorUserProfile profile_;
  double intuitive_angle_;
  bool inverted_ = false;
  double offset_ = 0.0;  // learnt, fading between episodes
  double belief_;
  // Running circular mean of the observed error, as a vector (angles near +-pi must not cancel);
  // its angle is the mismatch the user feels.
  Eigen::Vector2d recent_error_ = Eigen::Vector2d(1.0, 0.0);
  Eigen::Vector2d expected_ = Eigen::Vector2d::Zero();  // where the last command should move
  Rng rng_;
};

// Wraps an angle into (-pi, pi].
double wrap_angle(double a);

}  // namespace mimi
