#include "optimizer/param_space.h"

#include <gtest/gtest.h>

#include <numbers>

namespace mimi {
namespace {

ParamSpace angle_and_weight() {
  return ParamSpace{{{"theta", 0.0, 2 * std::numbers::pi, true}, {"w", -1.0, 1.0, false}}};
}

TEST(ParamSpace, UnitCubeRoundTrip) {
  const ParamSpace space = angle_and_weight();
  const Eigen::Vector2d x(std::numbers::pi, 0.5);
  const Eigen::VectorXd u = space.to_unit(x);
  EXPECT_NEAR(u[0], 0.5, 1e-12);
  EXPECT_NEAR(u[1], 0.75, 1e-12);
  EXPECT_TRUE(space.from_unit(u).isApprox(x));
}

TEST(ParamSpace, CanonicalWrapsPeriodicAndClampsTheRest) {
  const ParamSpace space = angle_and_weight();
  const Eigen::VectorXd c = space.canonical(Eigen::Vector2d(-0.5, 3.0));
  EXPECT_NEAR(c[0], 2 * std::numbers::pi - 0.5, 1e-12);
  EXPECT_EQ(c[1], 1.0);
  EXPECT_EQ(space.canonical(Eigen::Vector2d(2 * std::numbers::pi, 0))[0], 0.0);
}

TEST(ParamSpace, Contains) {
  const ParamSpace space = angle_and_weight();
  EXPECT_TRUE(space.contains(Eigen::Vector2d(0.0, 1.0)));
  EXPECT_FALSE(space.contains(Eigen::Vector2d(2 * std::numbers::pi, 0.0)));  // high is open
  EXPECT_FALSE(space.contains(Eigen::Vector2d(1.0, 1.01)));
  EXPECT_FALSE(space.contains(Eigen::Vector2d(std::nan(""), 0.0)));
  EXPECT_FALSE(space.contains(Eigen::Vector3d(1.0, 0.0, 0.0)));
}

TEST(ParamSpace, ValidateNamesTheBadDimension) {
  EXPECT_THROW(ParamSpace{}.validate(), std::invalid_argument);
  try {
    ParamSpace{{{"gain", 1.0, 1.0, false}}}.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gain"), std::string::npos);
  }
}

}  // namespace
}  // namespace mimi
