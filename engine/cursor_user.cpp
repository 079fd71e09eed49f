#include "engine/cursor_user.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mimi {

namespace {
constexpr double kPi = std::numbers::pi;
// Weight of the newest observation in the running mean of the error (about 10 steps).
constexpr double kErrorSmoothing = 0.1;

Eigen::Vector2d unit(double angle) {
  return {std::cos(angle), std::sin(angle)};
}
double angle_of(const Eigen::Vector2d& v) {
  return std::atan2(v.y(), v.x());
}

}  // namespace

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

CursorUserProfile cursor_user_profile(const std::string& name) {
  CursorUserProfile p;
  p.name = name;
  if (name == "adaptive") return p;
  if (name == "novice") {
    p.rate = 0.002;
    p.retention = 0.3;
    p.flip_chance = 0.01;
    p.noise_base = 0.25;
    p.noise_per_mismatch = 0.5;
    p.explore_base = 0.05;
    p.explore_per_mismatch = 0.2;
    return p;
  }
  if (name == "expert") {
    p.rate = 0.01;
    p.retention = 0.7;
    p.flip_chance = 0.05;
    p.noise_base = 0.08;
    p.noise_per_mismatch = 0.25;
    p.explore_base = 0.01;
    p.explore_per_mismatch = 0.1;
    return p;
  }
  if (name == "random") {
    p.goal_directed = false;
    return p;
  }
  if (name == "oracle") {
    p.knows_interface = true;
    return p;
  }
  throw std::invalid_argument("unknown cursor user profile '" + name +
                              "' (expected adaptive, novice, expert, random or oracle)");
}

CursorUser::CursorUser(CursorUserProfile profile, double intuitive_angle, std::uint64_t seed)
    : profile_(std::move(profile)),
      intuitive_angle_(wrap_angle(intuitive_angle)),
      belief_(intuitive_angle_),
      rng_(seed) {}

void CursorUser::begin_episode() {
  offset_ *= profile_.retention;
  belief_ = wrap_angle(intuitive_angle_ + (inverted_ ? kPi : 0.0) + offset_);
}

double CursorUser::felt_mismatch() const {
  return std::abs(angle_of(recent_error_));
}

Eigen::Vector2d CursorUser::command(const CursorEnv& env, double theta) {
  const double target = angle_of(env.goal() - env.position());
  if (!profile_.goal_directed) return unit(rng_.uniform(0.0, 2.0 * kPi));
  if (profile_.knows_interface) return unit(target - theta);

  const double mismatch = felt_mismatch();
  const double explore = profile_.explore_base + profile_.explore_per_mismatch * mismatch;
  const double sd = profile_.noise_base + profile_.noise_per_mismatch * mismatch;
  const double hand = rng_.uniform() < explore ? rng_.uniform(0.0, 2.0 * kPi)
                                               : target - belief_ + sd * rng_.normal();
  expected_ = unit(hand + belief_);
  return unit(hand);
}

void CursorUser::observe(const Eigen::Vector2d& before, const Eigen::Vector2d& after) {
  if (!profile_.goal_directed || profile_.knows_interface) return;
  const Eigen::Vector2d motion = after - before;
  if (motion.norm() < 1e-12) return;  // refused at the wall: nothing to learn from
  // The error is the angle from where the user expected the cursor to go to where it went.
  const double error = wrap_angle(angle_of(motion) - angle_of(expected_));
  recent_error_ += kErrorSmoothing * (unit(error) - recent_error_);
  offset_ = wrap_angle(offset_ + profile_.rate * error);
  // Learnt past a quarter turn, the belief is nearer the other habit: the user now reads the
  // mapping as that habit plus the rest (the belief stays), so fading pulls it to the nearer one.
  if (std::abs(offset_) > kPi / 2) {
    inverted_ = !inverted_;
    offset_ = wrap_angle(offset_ - kPi);
  }
  if (felt_mismatch() > 0.75 * kPi && rng_.uniform() < profile_.flip_chance) {
    inverted_ = !inverted_;
    offset_ = 0.0;
    recent_error_ = unit(wrap_angle(angle_of(recent_error_) - kPi));
  }
  belief_ = wrap_angle(intuitive_angle_ + (inverted_ ? kPi : 0.0) + offset_);
}

nlohmann::json CursorUser::save() const {
  return {{"inverted", inverted_},
          {"offset", offset_},
          {"belief", belief_},
          {"recent_error", {recent_error_.x(), recent_error_.y()}},
          {"expected", {expected_.x(), expected_.y()}},
          {"rng", rng_.save()}};
}

void CursorUser::load(const nlohmann::json& state) {
  inverted_ = state.at("inverted").get<bool>();
  offset_ = state.at("offset").get<double>();
  belief_ = state.at("belief").get<double>();
  recent_error_ = {state.at("recent_error").at(0).get<double>(),
                   state.at("recent_error").at(1).get<double>()};
  expected_ = {state.at("expected").at(0).get<double>(), state.at("expected").at(1).get<double>()};
  rng_.load(state.at("rng").get<std::string>());
}

}  // namespace mimi
