#include "engine/lander_user.h"

#include <gtest/gtest.h>

#include "engine/interface.h"

namespace mimi {
namespace {

double success_rate(const std::string& profile, const LinearInterface::Weights& w, int users) {
  LinearInterface iface(w);
  int successes = 0, episodes = 0;
  for (int s = 0; s < users; ++s) {
    LanderUser user(lander_user_profile(profile), 10 + s);
    LunarLander env;
    for (int e = 0; e < 5; ++e) {
      env.reset(100 * s + e);
      LanderStep step;
      while (!env.done()) {
        const Eigen::Vector4d c = user.command(env, iface.weights());
        const Eigen::Vector2d a = iface.act(c);
        step = env.step(a);
        user.observe(c, a);
      }
      successes += step.success;
      ++episodes;
    }
  }
  return static_cast<double>(successes) / episodes;
}

LinearInterface::Weights scrambled() {
  LinearInterface::Weights w;
  w << -0.2, 0.1, 0.7, 0.3,  //
      0.6, -0.8, 0.0, 0.1;
  return w;
}

TEST(LanderUser, ProfilesByName) {
  EXPECT_FALSE(lander_user_profile("pilot").knows_interface);
  EXPECT_TRUE(lander_user_profile("oracle").knows_interface);
  EXPECT_THROW(lander_user_profile("astronaut"), std::invalid_argument);
}

TEST(LanderUser, CommandsStayInRange) {
  LanderUser user(lander_user_profile("pilot"), 3);
  LunarLander env;
  env.reset(3);
  for (int i = 0; i < 50 && !env.done(); ++i) {
    const Eigen::Vector4d c = user.command(env, scrambled());
    EXPECT_LE(c.cwiseAbs().maxCoeff(), 1.0);
    env.step(LinearInterface(scrambled()).act(c));
  }
}

TEST(LanderUser, IntuitiveMappingLandsAndAScrambledOneMostlyDoesNot) {
  const double intuitive = success_rate("pilot", LanderUser::intuitive_mapping(), 4);
  const double hard = success_rate("pilot", scrambled(), 4);
  EXPECT_GE(intuitive, 0.7);
  EXPECT_LT(hard, intuitive - 0.3);
}

TEST(LanderUser, OracleInvertsTheTrueInterface) {
  LinearInterface::Weights w;
  w << 1.0, 0.0, 0.0, 0.0,  //
      0.0, 0.0, 0.0, 1.0;
  EXPECT_GE(success_rate("oracle", w, 2), 0.8);
}

TEST(LanderUser, ModelLearnsTheInterface) {
  LanderUser user(lander_user_profile("pilot"), 5);
  const LinearInterface iface(scrambled());
  const double before = (user.model() - scrambled()).norm();
  Rng rng(2);
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector4d c;
    for (int k = 0; k < 4; ++k) c[k] = rng.uniform(-1, 1);
    user.observe(c, iface.act(c));
  }
  EXPECT_LT((user.model() - scrambled()).norm(), 0.3 * before);
}

}  // namespace
}  // namespace mimi
