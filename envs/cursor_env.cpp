#include "envs/cursor_env.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "envs/rng.h"

namespace mimi {

void CursorEnv::reset(std::uint64_t seed) {
  Rng rng(seed);
  goal_angle_ = rng.uniform(0.0, 2.0 * std::numbers::pi);
  position_ = Eigen::Vector2d::Constant(0.5);
  goal_ = position_ +
          config_.goal_radius * Eigen::Vector2d(std::cos(goal_angle_), std::sin(goal_angle_));
  steps_ = 0;
  done_ = false;
  success_ = false;
  step_distances_.clear();
  step_distances_.reserve(config_.max_steps);
}

CursorStep CursorEnv::step(const Eigen::Vector2d& action) {
  if (done_) throw std::logic_error("CursorEnv::step called on a finished episode");
  step_distances_.push_back(distance_to_goal());
  const double norm = action.norm();
  if (std::isfinite(norm) && norm > 0.0) {
    const Eigen::Vector2d next = position_ + config_.speed * action / norm;
    const bool inside = (next.array() >= 0.0).all() && (next.array() < 1.0).all();
    if (inside) position_ = next;
  }
  ++steps_;
  success_ = distance_to_goal() <= config_.success_radius;
  done_ = success_ || steps_ >= config_.max_steps;
  return {done_, success_};
}

double cursor_episode_reward(const std::vector<double>& step_distances, int max_steps) {
  if (step_distances.empty()) throw std::invalid_argument("cursor reward of an empty episode");
  const int steps = static_cast<int>(step_distances.size());
  if (steps > max_steps) throw std::invalid_argument("cursor episode longer than max_steps");
  const double p = static_cast<double>(steps) / max_steps;
  const Eigen::Map<const Eigen::VectorXd> d(step_distances.data(), steps);
  return p * -d.mean() + (1.0 - p) * -d[steps - 1];
}

Scene CursorEnv::scene(const Eigen::Vector2d& command, const Eigen::Vector2d& action) const {
  const Color white{255, 255, 255}, grey{90, 90, 90};
  Scene s;
  s.world_min = Eigen::Vector2f(-0.05f, -0.05f);
  s.world_max = Eigen::Vector2f(1.05f, 1.05f);
  s.background = Color{20, 20, 24};
  s.add(ScenePolygon{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}, Color{0, 0, 0}, true, grey, 0.004f});
  s.add(SceneCircle{goal_.cast<float>(),
                    static_cast<float>(config_.success_radius),
                    Color{40, 200, 90},
                    true,
                    {},
                    0.0f});
  const Eigen::Vector2f p = position_.cast<float>();
  auto arrow = [&](const Eigen::Vector2d& v, Color c) {
    if (!(v.norm() > 0.0)) return;
    const Eigen::Vector2f dir = v.normalized().cast<float>();
    const Eigen::Vector2f tip = p + 0.12f * dir;
    const Eigen::Vector2f side(-dir.y(), dir.x());
    s.add(ScenePolyline{{p, tip}, c, 0.006f});
    s.add(ScenePolygon{
        {tip + 0.025f * dir, tip + 0.015f * side, tip - 0.015f * side}, c, true, {}, 0});
  };
  arrow(command, Color{240, 180, 40});
  arrow(action, Color{90, 160, 255});
  s.add(SceneCircle{p, 0.02f, white, true, {}, 0.0f});
  return s;
}

}  // namespace mimi
