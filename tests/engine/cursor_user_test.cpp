#include "engine/cursor_user.h"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "engine/interface.h"

namespace mimi {
namespace {

constexpr double kPi = std::numbers::pi;

// 10 practice episodes on the identity, then 10 on each of thetas in turn; the mean ground-truth
// reward of the last 10, over a few users.
double last_block_reward(const std::string& profile, double phi,
                         const std::vector<double>& thetas) {
  double total = 0.0;
  int n = 0;
  const int episodes = 10 * static_cast<int>(thetas.size() + 1);
  for (int s = 0; s < 6; ++s) {
    CursorUser user(cursor_user_profile(profile), phi, 100 + s);
    RotationInterface iface(0.0);
    CursorEnv env;
    for (int e = 0; e < episodes; ++e) {
      if (e % 10 == 0 && e > 0) iface.set_params(Eigen::VectorXd::Constant(1, thetas[e / 10 - 1]));
      env.reset(1000 * s + e);
      user.begin_episode();
      while (!env.done()) {
        const Eigen::Vector2d before = env.position();
        env.step(iface.act(user.command(env, iface.theta())));
        user.observe(before, env.position());
      }
      if (e >= episodes - 10) {
        total += cursor_episode_reward(env.step_distances(), 300);
        ++n;
      }
    }
  }
  return total / n;
}
double block_reward(const std::string& profile, double phi, double theta) {
  return last_block_reward(profile, phi, {theta});
}

TEST(CursorUser, ProfilesByName) {
  EXPECT_EQ(cursor_user_profile("adaptive").name, "adaptive");
  EXPECT_LT(cursor_user_profile("novice").rate, cursor_user_profile("expert").rate);
  EXPECT_FALSE(cursor_user_profile("random").goal_directed);
  EXPECT_TRUE(cursor_user_profile("oracle").knows_interface);
  EXPECT_THROW(cursor_user_profile("superhuman"), std::invalid_argument);
}

TEST(CursorUser, CommandsAreUnitVectorsAndSeeded) {
  CursorEnv env;
  env.reset(3);
  CursorUser a(cursor_user_profile("adaptive"), 0.0, 9), b(cursor_user_profile("adaptive"), 0.0, 9);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d ca = a.command(env, 0.0), cb = b.command(env, 0.0);
    EXPECT_EQ(ca, cb);
    EXPECT_NEAR(ca.norm(), 1.0, 1e-12);
  }
}

TEST(CursorUser, IntuitiveInterfaceIsNearTheOracle) {
  EXPECT_GT(block_reward("adaptive", 0.0, 0.0), -0.09);
  EXPECT_NEAR(block_reward("oracle", 0.0, kPi / 2), -0.0769, 1e-3);
  EXPECT_LT(block_reward("random", 0.0, 0.0), -0.4);
}

TEST(CursorUser, InversionIsEasierThanNinetyDegrees) {
  const double inverted = block_reward("adaptive", 0.0, kPi);
  const double quarter = block_reward("adaptive", 0.0, kPi / 2);
  const double worst = block_reward("adaptive", 0.0, 2.2);
  EXPECT_GT(inverted, quarter + 0.03);
  EXPECT_GT(quarter, worst + 0.03);
  EXPECT_GT(block_reward("adaptive", 0.0, 0.0), quarter + 0.05);
}

// A block at -137 degrees, where the user learns far toward the rotation without seeing it as an
// inversion, must not spoil a near-inverted one after it (it once did: the learnt offset kept
// fading back to the habit, 90 degrees away, and the inversion was never found again).
TEST(CursorUser, AnInversionStaysEasyAfterALongDetour) {
  const double after_detour = last_block_reward("adaptive", 0.0, {3.89, 3.05});
  EXPECT_GT(after_detour, block_reward("adaptive", 0.0, kPi / 2));
  EXPECT_GT(after_detour, block_reward("adaptive", 0.0, 3.05) - 0.04);
}

TEST(CursorUser, IntuitiveAngleShiftsWhatIsEffortless) {
  const double phi = 2.0;
  EXPECT_NEAR(block_reward("adaptive", phi, phi), block_reward("adaptive", 0.0, 0.0), 0.01);
  EXPECT_LT(block_reward("adaptive", phi, 0.0), block_reward("adaptive", phi, phi) - 0.05);
}

TEST(CursorUser, BeliefLearnsFromObservedMotionAndPartlyFades) {
  CursorUser user(cursor_user_profile("adaptive"), 0.0, 1);
  CursorEnv env;
  env.reset(1);
  const double theta = 0.8;
  RotationInterface iface(theta);
  for (int i = 0; i < 100 && !env.done(); ++i) {
    const Eigen::Vector2d before = env.position();
    env.step(iface.act(user.command(env, theta)));
    user.observe(before, env.position());
  }
  EXPECT_GT(user.belief(), 0.05);  // pulled toward theta
  EXPECT_LT(user.belief(), theta);
  const double learnt = user.belief();
  user.begin_episode();
  EXPECT_NEAR(user.belief(), 0.5 * learnt, 1e-9);
}

TEST(WrapAngle, IntoMinusPiPi) {
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.3), 0.3, 1e-12);
}

}  // namespace
}  // namespace mimi
