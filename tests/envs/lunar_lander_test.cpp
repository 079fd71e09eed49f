#include "envs/lunar_lander.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "envs/rng.h"

namespace mimi {
namespace {

// Observations of an episode flown with seeded random actions.
std::vector<LanderObservation> fly_random(std::uint64_t seed, std::uint64_t action_seed,
                                          int steps) {
  LunarLander env;
  env.reset(seed);
  Rng actions(action_seed);
  std::vector<LanderObservation> trajectory{env.observation()};
  while (!env.done() && env.steps() < steps) {
    env.step({actions.uniform(-1, 1), actions.uniform(-1, 1)});
    trajectory.push_back(env.observation());
  }
  return trajectory;
}

TEST(LunarLander, SameSeedAndActionsGiveTheSameTrajectoryBitForBit) {
  const auto a = fly_random(42, 7, 200);
  const auto b = fly_random(42, 7, 200);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t t = 0; t < a.size(); ++t) ASSERT_EQ(a[t], b[t]) << "step " << t;
  EXPECT_NE(fly_random(43, 7, 200)[1], a[1]);
}

TEST(LunarLander, ResetGivesGymsFirstObservation) {
  LunarLander env(LanderConfig{PadPlacement::kCenter, 500});
  env.reset(0);
  const LanderObservation& s = env.observation();
  EXPECT_NEAR(s[0], 0.0, 0.02);  // top centre, pushed a little
  EXPECT_GT(s[1], 1.3);          // (H - (H/4 + 18/30)) / (H/2) = 1.41
  EXPECT_LT(s[1], 1.45);
  EXPECT_EQ(s[6], 0.0);
  EXPECT_EQ(s[7], 0.0);
  EXPECT_EQ(env.steps(), 0);
  EXPECT_FALSE(env.done());
}

TEST(LunarLander, CenterPadIsGymsPad) {
  LunarLander env(LanderConfig{PadPlacement::kCenter, 500});
  env.reset(3);
  EXPECT_EQ(env.pad_chunk(), 5);
  EXPECT_DOUBLE_EQ(env.pad_x1(), 8.0);
  EXPECT_DOUBLE_EQ(env.pad_x2(), 12.0);
  EXPECT_DOUBLE_EQ(env.pad_y(), 400.0 / 30.0 / 4.0);
  EXPECT_DOUBLE_EQ(env.pad_center_obs_x(), 0.0);
}

TEST(LunarLander, RandomPadCoversChunksOneToNine) {
  LunarLander env;
  std::set<int> chunks;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    env.reset(seed);
    chunks.insert(env.pad_chunk());
  }
  EXPECT_EQ(chunks, (std::set<int>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
}

TEST(LunarLander, MainEngineSlowsTheFall) {
  LunarLander off, on;
  off.reset(5);
  on.reset(5);
  for (int i = 0; i < 20; ++i) {
    off.step({-1.0, 0.0});
    on.step({1.0, 0.0});
  }
  EXPECT_GT(on.observation()[3], off.observation()[3] + 0.3);
}

TEST(LunarLander, SideEnginesTurnTheLanderBothWays) {
  LunarLander left, right;
  left.reset(9);
  right.reset(9);
  for (int i = 0; i < 10; ++i) {
    left.step({-1.0, -1.0});
    right.step({-1.0, 1.0});
  }
  EXPECT_GT(left.observation()[5], 0.05);  // firing left spins counter-clockwise
  EXPECT_LT(right.observation()[5], -0.05);
  // A lateral command inside the dead band does nothing beyond the noise-free free fall.
  LunarLander dead, idle;
  dead.reset(9);
  idle.reset(9);
  for (int i = 0; i < 10; ++i) {
    dead.step({-1.0, 0.4});
    idle.step({-1.0, 0.0});
  }
  EXPECT_EQ(dead.observation(), idle.observation());
}

TEST(LunarLander, FreeFallEndsOnTheGround) {
  LunarLander env;
  env.reset(1);
  LanderStep last;
  while (!env.done()) last = env.step({-1.0, 0.0});
  EXPECT_LT(env.steps(), 500);
  EXPECT_TRUE(last.crashed || last.at_rest);
  EXPECT_FALSE(last.success && last.crashed);
  EXPECT_THROW(env.step({0.0, 0.0}), std::logic_error);
}

TEST(LunarLander, CrashScoresMinus100) {
  LunarLander env;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    env.reset(seed);
    LanderStep last;
    while (!env.done()) last = env.step({-1.0, 0.0});
    if (last.crashed && !last.at_rest) {
      EXPECT_EQ(last.reward, -100.0);
      EXPECT_FALSE(last.success);
      return;
    }
  }
  FAIL() << "no free fall crashed in 20 seeds";
}

TEST(LunarLander, EpisodeStopsAtMaxSteps) {
  LunarLander env(LanderConfig{PadPlacement::kRandom, 30});
  env.reset(2);
  int steps = 0;
  while (!env.done()) {
    env.step({0.2, 0.0});  // hovering thrust: still airborne after 30 steps
    ++steps;
  }
  EXPECT_EQ(steps, 30);
  EXPECT_FALSE(env.last_step().crashed);
}

TEST(LunarLander, NonFiniteActionIsIdle) {
  LunarLander a, b;
  a.reset(4);
  b.reset(4);
  a.step({std::nan(""), INFINITY});
  b.step({-1.0, 0.0});
  EXPECT_EQ(a.observation(), b.observation());
}

TEST(LunarLander, MiStateIsXYAngle) {
  LunarLander env;
  env.reset(6);
  env.step({1.0, 1.0});
  const LanderObservation& s = env.observation();
  EXPECT_EQ(env.mi_state(), Eigen::Vector3d(s[0], s[1], s[4]));
}

TEST(LunarLander, SceneHasTerrainFlagsLegsAndHull) {
  LunarLander env;
  env.reset(8);
  const Scene scene = env.scene();
  int polygons = 0, lines = 0;
  for (const SceneItem& item : scene.items) {
    polygons += std::holds_alternative<ScenePolygon>(item);
    lines += std::holds_alternative<ScenePolyline>(item);
  }
  EXPECT_EQ(polygons, 10 + 2 + 2 + 1);  // terrain chunks, flags, legs, hull
  EXPECT_EQ(lines, 2);                  // flag poles
  EXPECT_FLOAT_EQ(scene.world_max.x(), 20.0f);
}

}  // namespace
}  // namespace mimi
