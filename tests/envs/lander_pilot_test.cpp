#include "envs/lander_pilot.h"

#include <gtest/gtest.h>

namespace mimi {
namespace {

// The levels on 100 episodes are checked by `mimi pilot`; here on 40.
TEST(LanderPilot, CenterPadReturnsAtLeast200) {
  const PilotSummary s = fly_lander_pilot(PadPlacement::kCenter, 40, 1000);
  EXPECT_GE(s.mean_return, 200.0);
  EXPECT_EQ(s.episodes, 40);
}

TEST(LanderPilot, RandomPadsSucceedAtLeast80Percent) {
  const PilotSummary s = fly_lander_pilot(PadPlacement::kRandom, 40, 2000);
  EXPECT_GE(s.success_rate, 0.8);
  EXPECT_LE(s.crash_rate, 0.1);
}

TEST(LanderPilot, IsDeterministic) {
  const PilotSummary a = fly_lander_pilot(PadPlacement::kRandom, 5, 17);
  const PilotSummary b = fly_lander_pilot(PadPlacement::kRandom, 5, 17);
  EXPECT_EQ(a.mean_return, b.mean_return);
  EXPECT_EQ(a.steps, b.steps);
}

TEST(LanderPilot, SteersTowardsThePad) {
  LanderObservation s = LanderObservation::Zero();
  s[1] = 1.0;  // high up, level, still
  // Pad to the right: lean right (clockwise), which a lateral command above 0.5 does.
  EXPECT_GT(lander_pilot_action(s, 0.6)[1], 0.5);
  EXPECT_LT(lander_pilot_action(s, -0.6)[1], -0.5);
  // Falling fast above the pad: full main engine.
  s[3] = -1.0;
  s[1] = 0.2;
  EXPECT_EQ(lander_pilot_action(s, 0.0)[0], 1.0);
}

TEST(LanderPilot, AfterTouchdownOnlyBrakes) {
  LanderObservation s = LanderObservation::Zero();
  s[6] = 1.0;
  s[4] = 0.3;  // tilted, but legs down: no attitude correction
  EXPECT_EQ(lander_pilot_action(s, 0.5)[1], 0.0);
  EXPECT_EQ(lander_pilot_action(s, 0.5)[0], -1.0);
}

}  // namespace
}  // namespace mimi
