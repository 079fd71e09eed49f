// The 2D cursor task of the paper: move from the centre of the unit box to a target on the
// circle of radius 0.5 around it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "envs/scene.h"

namespace mimi {

struct CursorConfig {
  double speed = 0.02;  // distance moved per step
  double success_radius = 0.05;
  double goal_radius = 0.5;  // targets lie on this circle around the centre
  int max_steps = 300;       // T
};

struct CursorStep {
  bool done = false;
  bool success = false;
};

class CursorEnv {
 public:
  explicit CursorEnv(CursorConfig config = {}) : config_(config) {}

  // Starts an episode: position (0.5, 0.5), goal at a uniform random angle drawn from seed.
  void reset(std::uint64_t seed);
  // Moves speed along the unit direction of action; a move that would leave [0,1)^2 is refused.
  // A zero (or non-finite) action does not move. Calling step after done is an error.
  CursorStep step(const Eigen::Vector2d& action);

  const CursorConfig& config() const { return config_; }
  const Eigen::Vector2d& position() const { return position_; }
  const Eigen::Vector2d& goal() const { return goal_; }
  double goal_angle() const { return goal_angle_; }
  double distance_to_goal() const { return (goal_ - position_).norm(); }
  int steps() const { return steps_; }
  bool done() const { return done_; }
  bool success() const { return success_; }
  // Distances to the goal of the states from which each step was taken (d_0 .. d_{|tau|-1}).
  const std::vector<double>& step_distances() const { return step_distances_; }

  // The current frame; command and action (unit vectors or zero) are drawn as arrows if given.
  Scene scene(const Eigen::Vector2d& command = Eigen::Vector2d::Zero(),
              const Eigen::Vector2d& action = Eigen::Vector2d::Zero()) const;

 private:
  CursorConfig config_;
  Eigen::Vector2d position_ = Eigen::Vector2d::Constant(0.5);
  Eigen::Vector2d goal_ = Eigen::Vector2d::Constant(0.5);
  double goal_angle_ = 0.0;
  int steps_ = 0;
  bool done_ = true;
  bool success_ = false;
  std::vector<double> step_distances_;
};

// Ground-truth reward of an episode (DESIGN.md): with p = |tau|/T,
// r = p * mean_t(-d_t) + (1 - p) * (-d_last); reaching the target is an absorbing state.
// Throws std::invalid_argument for an empty episode or more steps than max_steps.
double cursor_episode_reward(const std::vector<double>& step_distances, int max_steps);

}  // namespace mimi
