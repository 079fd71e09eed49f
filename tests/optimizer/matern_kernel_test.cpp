#include "optimizer/matern_kernel.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>

namespace mimi {
namespace {

MaternKernel make_kernel(std::vector<bool> periodic, double length, double amplitude = 1.0) {
  MaternKernel k;
  k.length_scales = Eigen::VectorXd::Constant(static_cast<int>(periodic.size()), length);
  k.amplitude = amplitude;
  k.noise = 0.0;
  k.periodic = periodic;
  return k;
}

TEST(MaternKernel, MatchesTheClosedFormOnPlainDimensions) {
  MaternKernel k = make_kernel({false, false}, 1.0, 2.0);
  k.length_scales << 0.5, 2.0;
  Eigen::VectorXd a(2), b(2);
  a << 0.1, 0.2;
  b << 0.4, 0.9;
  const double r = std::sqrt(std::pow(0.3 / 0.5, 2) + std::pow(0.7 / 2.0, 2));
  const double expected =
      2.0 * (1 + std::sqrt(5.0) * r + 5.0 * r * r / 3.0) * std::exp(-std::sqrt(5.0) * r);
  EXPECT_NEAR(k(a, b), expected, 1e-14);
  EXPECT_DOUBLE_EQ(k(a, a), 2.0);
}

TEST(MaternKernel, PeriodicDimensionWrapsAround) {
  const MaternKernel k = make_kernel({true}, 0.2);
  Eigen::VectorXd lo(1), hi(1), mid(1);
  lo << 0.01;
  hi << 0.99;
  mid << 0.5;
  // 0.01 and 0.99 are 0.02 apart on the circle: as close as 0.50 and 0.52.
  Eigen::VectorXd mid2(1);
  mid2 << 0.52;
  EXPECT_NEAR(k(lo, hi), k(mid, mid2), 1e-12);
  EXPECT_GT(k(lo, hi), k(lo, mid));
  // A whole period is no distance at all.
  Eigen::VectorXd lo_plus_one(1);
  lo_plus_one << 1.01;
  EXPECT_NEAR(k(lo, lo_plus_one), 1.0, 1e-12);
  // The plain kernel sees 0.01 and 0.99 as far apart.
  const MaternKernel plain = make_kernel({false}, 0.2);
  EXPECT_LT(plain(lo, hi), 0.01);
}

TEST(MaternKernel, GramIsPositiveDefiniteWithPeriodicDimensions) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double length : {0.05, 0.3, 3.0}) {
    const MaternKernel k = make_kernel({true, false, true}, length);
    Eigen::MatrixXd X(3, 40);
    for (int c = 0; c < X.cols(); ++c)
      for (int i = 0; i < 3; ++i) X(i, c) = u(rng);
    const Eigen::MatrixXd K = k.gram(X);
    EXPECT_TRUE(K.isApprox(K.transpose()));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(K);
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-10) << "length " << length;
  }
}

TEST(MaternKernel, GramAddsNoiseOnTheDiagonalOnly) {
  MaternKernel k = make_kernel({false}, 0.3, 1.5);
  k.noise = 0.25;
  Eigen::MatrixXd X(1, 2);
  X << 0.2, 0.4;
  const Eigen::MatrixXd K = k.gram(X);
  EXPECT_DOUBLE_EQ(K(0, 0), 1.75);
  EXPECT_DOUBLE_EQ(K(0, 1), k(X.col(0), X.col(1)));
}

TEST(MaternKernel, CrossGradientMatchesFiniteDifferences) {
  MaternKernel k = make_kernel({false, true, false}, 0.4, 1.3);
  k.length_scales << 0.3, 0.2, 0.7;
  Eigen::MatrixXd X(3, 5);
  X << 0.1, 0.5, 0.9, 0.3, 0.02,  //
      0.95, 0.05, 0.5, 0.7, 0.3,  //
      0.4, 0.6, 0.1, 0.8, 0.5;
  Eigen::VectorXd x(3);
  x << 0.35, 0.98, 0.45;
  const Eigen::MatrixXd J = k.cross_gradient(X, x);
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const Eigen::VectorXd fd = (k.cross(X, xp) - k.cross(X, xm)) / (2 * h);
    for (int a = 0; a < 5; ++a) EXPECT_NEAR(J(a, i), fd[a], 1e-7) << "dim " << i << " point " << a;
  }
  // At an observed point the gradient is zero (the kernel is flat at r = 0), not NaN.
  EXPECT_TRUE(k.cross_gradient(X, X.col(2)).row(2).isZero(0.0));
}

TEST(MaternKernel, LogParamsRoundTrip) {
  MaternKernel k = make_kernel({false, true}, 0.4, 1.3);
  k.noise = 0.01;
  MaternKernel k2 = k;
  k2.set_log_params(k.log_params());
  EXPECT_TRUE(k2.length_scales.isApprox(k.length_scales));
  EXPECT_NEAR(k2.amplitude, 1.3, 1e-14);
  EXPECT_NEAR(k2.noise, 0.01, 1e-16);
}

}  // namespace
}  // namespace mimi
