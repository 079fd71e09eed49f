// The runner's view of a task: reset, step with an action, and what to record and score.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "envs/cursor_env.h"
#include "envs/lunar_lander.h"
#include "envs/scene.h"

namespace mimi {

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string name() const = 0;
  virtual void reset(std::uint64_t seed) = 0;
  // Throws std::logic_error after done().
  virtual void step(const Eigen::VectorXd& action) = 0;
  virtual bool done() const = 0;
  virtual bool success() const = 0;
  virtual int steps() const = 0;
  // What the recorder stores per step (cursor: position; lander: gym's 8-D observation).
  virtual Eigen::VectorXd state() const = 0;
  // The features MI is scored on, selected from state() (cursor: x, y; lander: x, y, angle).
  virtual Eigen::VectorXd mi_features(const Eigen::VectorXd& state) const = 0;
  // What the episode is about (cursor: target x, y; lander: pad x1, x2, y).
  virtual Eigen::VectorXd goal() const = 0;
  // The episode's ground truth: DESIGN.md's reward for the cursor, success 1/0 for the lander.
  virtual double true_reward() const = 0;
  virtual Scene scene(const Eigen::VectorXd& command, const Eigen::VectorXd& action) const = 0;

  // The concrete task, for the simulated users that plan in it (nullptr when it is another).
  virtual const CursorEnv* cursor() const { return nullptr; }
  virtual const LunarLander* lander() const { return nullptr; }
};

class CursorTask final : public Task {
 public:
  std::string name() const override { return "cursor"; }
  void reset(std::uint64_t seed) override { env_.reset(seed); }
  void step(const Eigen::VectorXd& action) override { env_.step(action.head<2>()); }
  bool done() const override { return env_.done(); }
  bool success() const override { return env_.success(); }
  int steps() const override { return env_.steps(); }
  Eigen::VectorXd state() const override { return env_.position(); }
  Eigen::VectorXd mi_features(const Eigen::VectorXd& state) const override {
    return state.head<2>();
  }
  Eigen::VectorXd goal() const override { return env_.goal(); }
  double true_reward() const override;
  Scene scene(const Eigen::VectorXd& command, const Eigen::VectorXd& action) const override;
  const CursorEnv* cursor() const override { return &env_; }

 private:
  CursorEnv env_;
};

class LanderTask final : public Task {
 public:
  std::string name() const override { return "lander"; }
  void reset(std::uint64_t seed) override { env_.reset(seed); }
  void step(const Eigen::VectorXd& action) override { env_.step(action.head<2>()); }
  bool done() const override { return env_.done(); }
  bool success() const override { return env_.last_step().success; }
  int steps() const override { return env_.steps(); }
  Eigen::VectorXd state() const override { return env_.observation(); }
  Eigen::VectorXd mi_features(const Eigen::VectorXd& state) const override {
    return Eigen::Vector3d(state[0], state[1], state[4]);
  }
  Eigen::VectorXd goal() const override {
    return Eigen::Vector3d(env_.pad_x1(), env_.pad_x2(), env_.pad_y());
  }
  double true_reward() const override { return success() ? 1.0 : 0.0; }
  Scene scene(const Eigen::VectorXd&, const Eigen::VectorXd&) const override {
    return env_.scene();
  }
  const LunarLander* lander() const override { return &env_; }

 private:
  LunarLander env_;
};

// "cursor" or "lander"; throws std::invalid_argument otherwise.
std::unique_ptr<Task> make_task(const std::string& name);

}  // namespace mimi
