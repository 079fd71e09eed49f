// The continuous Lunar Lander, ported to Box2D 2.4 from the public gym source, with the landing
// pad at a random terrain chunk (the paper's variant). One instance owns one b2World.
#pragma once

#include <box2d/box2d.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>

#include "envs/rng.h"
#include "envs/scene.h"

namespace mimi {

enum class PadPlacement { kCenter, kRandom };

struct LanderConfig {
  PadPlacement pad = PadPlacement::kRandom;
  int max_steps = 500;
};

struct LanderStep {
  double reward = 0.0;  // gym's shaped reward for this step (with the pad as the shaping target)
  bool done = false;
  bool crashed = false;        // the hull touched the ground
  bool out_of_bounds = false;  // |x| >= 1 in the observation
  bool at_rest = false;        // the lander's body fell asleep
  bool success = false;        // at rest, both legs down, between the flags, no crash
};

// gym's 8-D observation: x, y (relative to the screen centre and the pad height), vx, vy,
// angle, angular velocity, left and right leg contact.
using LanderObservation = Eigen::Matrix<double, 8, 1>;

class LunarLander {
 public:
  // gym's constants (pixels unless noted; SCALE pixels per metre).
  static constexpr int kFps = 50;
  static constexpr double kScale = 30.0;
  static constexpr double kMainEnginePower = 13.0;
  static constexpr double kSideEnginePower = 0.6;
  static constexpr double kInitialRandom = 1000.0;
  static constexpr int kChunks = 11;
  static constexpr double kViewportW = 600.0, kViewportH = 400.0;
  static constexpr double kWorldW = kViewportW / kScale, kWorldH = kViewportH / kScale;

  explicit LunarLander(LanderConfig config = {});
  ~LunarLander();
  LunarLander(const LunarLander&) = delete;
  LunarLander& operator=(const LunarLander&) = delete;

  // New terrain, pad and initial push from seed; the lander falls from the top centre.
  void reset(std::uint64_t seed);
  // action: main throttle (off below 0, 50%..100% above), lateral (left below -0.5, right above
  // 0.5), each clipped to [-1, 1]. Calling step after done is an error.
  LanderStep step(const Eigen::Vector2d& action);

  const LanderConfig& config() const { return config_; }
  const LanderObservation& observation() const { return observation_; }
  // The state that MI scoring uses: observation x, y and angle.
  Eigen::Vector3d mi_state() const { return {observation_[0], observation_[1], observation_[4]}; }
  int pad_chunk() const { return pad_chunk_; }
  double pad_x1() const { return pad_x1_; }  // world metres; the flags stand here
  double pad_x2() const { return pad_x2_; }
  double pad_y() const { return pad_y_; }
  // The pad centre in observation units (the pilot steers there).
  double pad_center_obs_x() const;
  int steps() const { return steps_; }
  bool done() const { return done_; }
  double total_reward() const { return total_reward_; }
  const LanderStep& last_step() const { return last_step_; }

  Scene scene() const;

 private:
  class ContactListener;
  void build_world(Rng& rng);
  void update_observation();

  LanderConfig config_;
  Rng rng_;
  std::unique_ptr<b2World> world_;
  std::unique_ptr<ContactListener> contacts_;
  b2Body* moon_ = nullptr;
  b2Body* lander_ = nullptr;
  std::array<b2Body*, 2> legs_{};
  std::array<bool, 2> leg_contact_{};
  bool hull_contact_ = false;

  std::array<double, kChunks> chunk_x_{};
  std::array<double, kChunks> terrain_y_{};
  int pad_chunk_ = kChunks / 2;
  double pad_x1_ = 0, pad_x2_ = 0, pad_y_ = 0;

  LanderObservation observation_ = LanderObservation::Zero();
  double prev_shaping_ = 0.0;
  double total_reward_ = 0.0;
  double main_power_ = 0.0, side_power_ = 0.0, side_direction_ = 0.0;  // last step, for drawing
  int steps_ = 0;
  bool done_ = true;
  LanderStep last_step_;
};

}  // namespace mimi
