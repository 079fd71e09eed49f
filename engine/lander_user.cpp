#include "engine/lander_user.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "envs/lander_pilot.h"

namespace mimi {

namespace {
constexpr double kResidualSmoothing = 0.05;
}  // namespace

LanderUserProfile lander_user_profile(const std::string& name) {
  LanderUserProfile p;
  p.name = name;
  if (name == "pilot") return p;
  if (name == "oracle") {
    p.knows_interface = true;
    return p;
  }
  throw std::invalid_argument("unknown lander user profile '" + name +
                              "' (expected pilot or oracle)");
}

LanderUser::Matrix24 LanderUser::intuitive_mapping() {
  Matrix24 m;
  m << 0.5, 0.5, 0.0, 0.0,  //
      0.0, 0.0, 0.5, -0.5;
  return m;
}

LanderUser::LanderUser(LanderUserProfile profile, std::uint64_t seed)
    : profile_(std::move(profile)), model_(intuitive_mapping()), rng_(seed) {}

Eigen::Vector4d LanderUser::solve(const Matrix24& m, const Eigen::Vector2d& wanted,
                                  double lambda) const {
  const Eigen::Vector4d rest = Eigen::Vector4d::Constant(profile_.rest);
  const Eigen::Matrix4d normal_matrix = m.transpose() * m + lambda * Eigen::Matrix4d::Identity();
  const Eigen::Vector4d c = rest + normal_matrix.ldlt().solve(m.transpose() * (wanted - m * rest));
  return c.cwiseMax(-1.0).cwiseMin(1.0);
}

Eigen::Vector4d LanderUser::command(const LunarLander& env, const Matrix24& weights) {
  const Eigen::Vector2d wanted = lander_pilot_action(env);
  if (profile_.knows_interface) return solve(weights, wanted, 1e-6);
  Eigen::Vector4d c = solve(model_, wanted, profile_.comfort);
  const double sd = profile_.noise_base + profile_.noise_per_error * recent_error_;
  for (int i = 0; i < 4; ++i) c[i] += sd * rng_.normal();
  return c.cwiseMax(-1.0).cwiseMin(1.0);
}

void LanderUser::observe(const Eigen::Vector4d& c, const Eigen::Vector2d& action) {
  if (profile_.knows_interface) return;
  const Eigen::Vector2d residual = action - model_ * c;
  recent_error_ += kResidualSmoothing * (residual.norm() - recent_error_);
  model_ += profile_.rate * residual * c.transpose();
}

nlohmann::json LanderUser::save() const {
  return {{"model", std::vector<double>(model_.data(), model_.data() + model_.size())},
          {"recent_error", recent_error_},
          {"rng", rng_.save()}};
}

void LanderUser::load(const nlohmann::json& state) {
  const auto model = state.at("model").get<std::vector<double>>();
  if (model.size() != 8) throw std::invalid_argument("lander user state: model needs 8 numbers");
  model_ = Eigen::Map<const Matrix24>(model.data());
  recent_error_ = state.at("recent_error").get<double>();
  rng_.load(state.at("rng").get<std::string>());
}

}  // namespace mimi
