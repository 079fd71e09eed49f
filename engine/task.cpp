#include "engine/task.h"

#include <stdexcept>

namespace mimi {

double CursorTask::true_reward() const {
  return cursor_episode_reward(env_.step_distances(), env_.config().max_steps);
}

Scene CursorTask::scene(const Eigen::VectorXd& command, const Eigen::VectorXd& action) const {
  const auto as2 = [](const Eigen::VectorXd& v) {
    return v.size() >= 2 ? Eigen::Vector2d(v.head<2>()) : Eigen::Vector2d::Zero();
  };
  return env_.scene(as2(command), as2(action));
}

std::unique_ptr<Task> make_task(const std::string& name) {
  if (name == "cursor") return std::make_unique<CursorTask>();
  if (name == "lander") return std::make_unique<LanderTask>();
  throw std::invalid_argument("unknown task '" + name + "' (expected cursor or lander)");
}

}  // namespace mimi
