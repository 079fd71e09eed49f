#include "envs/cursor_env.h"

#include <gtest/gtest.h>

#include <numbers>

namespace mimi {
namespace {

std::uint64_t seed_with_goal_on_left() {
  CursorEnv env;
  for (std::uint64_t seed = 0;; ++seed) {
    env.reset(seed);
    if (env.goal().x() < 0.3) return seed;
  }
}

TEST(CursorEnv, ResetStartsAtCentreWithGoalOnCircle) {
  CursorEnv env;
  env.reset(7);
  EXPECT_EQ(env.position(), Eigen::Vector2d(0.5, 0.5));
  EXPECT_NEAR(env.distance_to_goal(), 0.5, 1e-12);
  EXPECT_GE(env.goal_angle(), 0.0);
  EXPECT_LT(env.goal_angle(), 2 * std::numbers::pi);
  EXPECT_FALSE(env.done());
}

TEST(CursorEnv, SameSeedSameGoalOtherSeedOtherGoal) {
  CursorEnv a, b;
  a.reset(11);
  b.reset(11);
  EXPECT_EQ(a.goal(), b.goal());
  b.reset(12);
  EXPECT_NE(a.goal(), b.goal());
}

TEST(CursorEnv, GoalAnglesCoverTheCircle) {
  CursorEnv env;
  int quadrant[4] = {};
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    env.reset(seed);
    ++quadrant[static_cast<int>(env.goal_angle() / (std::numbers::pi / 2))];
  }
  for (int q : quadrant) EXPECT_GT(q, 70);
}

TEST(CursorEnv, StepMovesSpeedAlongUnitDirection) {
  CursorEnv env;
  env.reset(1);
  env.step({3.0, 4.0});
  EXPECT_NEAR(env.position().x(), 0.5 + 0.012, 1e-12);
  EXPECT_NEAR(env.position().y(), 0.5 + 0.016, 1e-12);
  env.step({0.0, 0.0});  // no direction: no move, but a step is taken
  EXPECT_NEAR(env.position().x(), 0.512, 1e-12);
  EXPECT_EQ(env.steps(), 2);
}

TEST(CursorEnv, MoveLeavingTheBoxIsRefused) {
  CursorEnv env;
  env.reset(seed_with_goal_on_left());
  for (int i = 0; i < 40; ++i) env.step({1.0, 0.0});
  const Eigen::Vector2d stuck = env.position();
  EXPECT_LT(stuck.x(), 1.0);
  EXPECT_GT(stuck.x(), 1.0 - 0.02 - 1e-9);
  env.step({1.0, 0.0});
  EXPECT_EQ(env.position(), stuck);
  env.step({-1.0, 0.0});  // moving back in is allowed
  EXPECT_NEAR(env.position().x(), stuck.x() - 0.02, 1e-12);
}

TEST(CursorEnv, StraightToTargetSucceedsIn23Steps) {
  CursorEnv env;
  env.reset(3);
  while (!env.done()) env.step(env.goal() - env.position());
  EXPECT_TRUE(env.success());
  EXPECT_EQ(env.steps(), 23);  // 0.5 - 23 * 0.02 = 0.04 <= 0.05 < 0.06
  EXPECT_LE(env.distance_to_goal(), 0.05);
}

TEST(CursorEnv, EpisodeEndsAfterTStepsAndRefusesMore) {
  CursorEnv env;
  env.reset(5);
  for (int i = 0; i < 299; ++i) EXPECT_FALSE(env.step({0.0, 0.0}).done);
  const CursorStep last = env.step({0.0, 0.0});
  EXPECT_TRUE(last.done);
  EXPECT_FALSE(last.success);
  EXPECT_EQ(env.step_distances().size(), 300u);
  EXPECT_THROW(env.step({1.0, 0.0}), std::logic_error);
}

TEST(CursorReward, MatchesTheAbsorbingStateFormula) {
  // p = 2/10, mean(-d) = -0.45, d_last = 0.4.
  EXPECT_NEAR(cursor_episode_reward({0.5, 0.4}, 10), 0.2 * -0.45 + 0.8 * -0.4, 1e-12);
  EXPECT_NEAR(cursor_episode_reward(std::vector<double>(300, 0.5), 300), -0.5, 1e-12);
  EXPECT_THROW(cursor_episode_reward({}, 300), std::invalid_argument);
  EXPECT_THROW(cursor_episode_reward({0.5, 0.4, 0.3}, 2), std::invalid_argument);
}

TEST(CursorReward, OracleScoresTheOracleLine) {
  // Straight to the target: 23 steps, d_t = 0.5 - 0.02 t, so
  // r = 23/300 * -0.28 + 277/300 * -0.06 = -0.07687 for every goal.
  CursorEnv env;
  double total = 0.0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    env.reset(seed);
    while (!env.done()) env.step(env.goal() - env.position());
    total += cursor_episode_reward(env.step_distances(), 300);
  }
  EXPECT_NEAR(total / 50, -0.076867, 1e-5);
}

TEST(CursorEnv, SceneDrawsBoxTargetCursorAndArrows) {
  CursorEnv env;
  env.reset(2);
  EXPECT_EQ(env.scene().items.size(), 3u);
  EXPECT_EQ(env.scene({1, 0}, {0, 1}).items.size(), 7u);
}

}  // namespace
}  // namespace mimi
