#include "engine/interface.h"

#include <gtest/gtest.h>

#include <numbers>

namespace mimi {
namespace {

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<int>(values.size()));
  int i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

TEST(RotationInterface, RotatesTheCommand) {
  RotationInterface rotation(std::numbers::pi / 2);
  const Eigen::VectorXd a = rotation.act(vec({1.0, 0.0}));
  EXPECT_NEAR(a[0], 0.0, 1e-12);
  EXPECT_NEAR(a[1], 1.0, 1e-12);
  rotation.set_params(vec({std::numbers::pi}));
  EXPECT_NEAR(rotation.act(vec({0.3, -0.4}))[0], -0.3, 1e-12);
  EXPECT_NEAR(RotationInterface(0.0).act(vec({0.3, -0.4}))[1], -0.4, 1e-12);
}

TEST(RotationInterface, HasOnePeriodicAngle) {
  RotationInterface rotation;
  ASSERT_EQ(rotation.space().size(), 1);
  const ParamDim& theta = rotation.space().dims[0];
  EXPECT_EQ(theta.name, "theta");
  EXPECT_TRUE(theta.periodic);
  EXPECT_DOUBLE_EQ(theta.low, 0.0);
  EXPECT_DOUBLE_EQ(theta.high, 2 * std::numbers::pi);
}

TEST(RotationInterface, WrapsAnglesIntoZeroTwoPi) {
  RotationInterface rotation;
  rotation.set_params(vec({2 * std::numbers::pi + 0.1}));
  EXPECT_NEAR(rotation.theta(), 0.1, 1e-12);
  rotation.set_params(vec({-0.1}));
  EXPECT_NEAR(rotation.theta(), 2 * std::numbers::pi - 0.1, 1e-12);
  rotation.set_params(vec({2 * std::numbers::pi}));
  EXPECT_EQ(rotation.theta(), 0.0);
}

TEST(RotationInterface, RejectsBadParamsAndCommands) {
  RotationInterface rotation(1.0);
  EXPECT_THROW(rotation.set_params(vec({std::nan("")})), std::invalid_argument);
  EXPECT_THROW(rotation.set_params(vec({1.0, 2.0})), std::invalid_argument);
  EXPECT_THROW(rotation.act(vec({1.0, 0.0, 0.0})), std::invalid_argument);
  EXPECT_DOUBLE_EQ(rotation.theta(), 1.0);  // a refused update leaves the interface as it was
}

TEST(LinearInterface, MapsFourDistancesToTwoClippedActions) {
  LinearInterface::Weights w;
  w << 0.5, 0.0, 0.0, 0.0,  //
      0.0, 1.0, -1.0, 0.0;
  LinearInterface linear(w);
  const Eigen::VectorXd a = linear.act(vec({0.4, 1.0, -1.0, 0.7}));
  EXPECT_DOUBLE_EQ(a[0], 0.2);
  EXPECT_DOUBLE_EQ(a[1], 1.0);  // 2.0 clipped
  EXPECT_DOUBLE_EQ(linear.act(vec({0.0, -1.0, 1.0, 0.0}))[1], -1.0);
}

TEST(LinearInterface, HasEightBoundedRowMajorParams) {
  LinearInterface linear;
  ASSERT_EQ(linear.space().size(), 8);
  EXPECT_EQ(linear.space().dims[0].name, "w00");
  EXPECT_EQ(linear.space().dims[7].name, "w13");
  for (const ParamDim& d : linear.space().dims) {
    EXPECT_FALSE(d.periodic);
    EXPECT_EQ(d.low, -1.0);
    EXPECT_EQ(d.high, 1.0);
  }
  linear.set_params(vec({0, 0, 0, 0.25, 0, 0, 0, 0}));
  EXPECT_EQ(linear.weights()(0, 3), 0.25);
  EXPECT_THROW(linear.set_params(vec({0, 0, 0, 1.5, 0, 0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(linear.act(vec({1, 2})), std::invalid_argument);
}

TEST(TaskInterface, PicksTheTasksInterface) {
  EXPECT_EQ(make_task_interface("cursor")->name(), "rotation");
  EXPECT_EQ(make_task_interface("lander")->name(), "linear");
  EXPECT_THROW(make_task_interface("pong"), std::invalid_argument);
}

}  // namespace
}  // namespace mimi
