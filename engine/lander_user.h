// Simulated lander users: they want the heuristic pilot's action and must find the hand pose
// (4 finger distances in [-1, 1]) that produces it through an unknown linear interface.
//
// The pilot model. The user keeps an internal model M (2x4) of the interface. It starts at their
// intuitive mapping (thumb-index and thumb-middle distances throttle, ring against little
// steer) and is learnt online by a slow least-mean-squares rule from the (command, action) pairs
// they see (the flames show the action): M += rate * (a - M c) c^T, so relearning a new
// interface takes several episodes, as for people. To act they
// pick the command closest to a comfortable resting pose r that their model says gives the
// wanted action a*: c = r + (M^T M + lambda I)^-1 M^T (a* - M r), clipped to [-1, 1], plus hand
// noise whose size grows with how wrong their model has lately been. The oracle uses the true
// matrix and no noise.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "envs/lunar_lander.h"
#include "envs/rng.h"

namespace mimi {

struct LanderUserProfile {
  std::string name = "pilot";
  bool knows_interface = false;  // the oracle
  double rate = 0.003;           // model learning rate per step
  double comfort = 0.3;          // lambda: pull toward the resting pose
  double rest = 0.2;             // resting pose, the same for all four fingers
  double noise_base = 0.05;      // hand noise sd with a perfect model
  double noise_per_error = 0.5;  // extra sd per unit of recent model error
};

// Profiles: pilot (default) and oracle. Throws std::invalid_argument for an unknown name.
LanderUserProfile lander_user_profile(const std::string& name);

class LanderUser {
 public:
  using Matrix24 = Eigen::Matrix<double, 2, 4>;
  LanderUser(LanderUserProfile profile, std::uint64_t seed);

  // The mapping the user expects before learning anything; the interface with these weights is
  // the one they operate effortlessly.
  static Matrix24 intuitive_mapping();

  // The 4-D command for env's current state; weights is the true interface, read only by the
  // oracle.
  Eigen::Vector4d command(const LunarLander& env, const Matrix24& weights);
  // What the user saw: their last command produced this action.
  void observe(const Eigen::Vector4d& command, const Eigen::Vector2d& action);

  const Matrix24& model() const { return model_; }
  double recent_error() const { return recent_error_; }
  const LanderUserProfile& profile() const { return profile_; }

  // The learnt model and the generator, for resuming exactly (the profile is not included).
  nlohmann::json save() const;
  void load(const nlohmann::json& state);

 private:
  Eigen::Vector4d solve(const Matrix24& m, const Eigen::Vector2d& wanted, double lambda) const;

  LanderUserProfile profile_;
  Matrix24 model_;
  double recent_error_ = 0.0;
  Rng rng_;
};

}  // namespace mimi
