#include "optimizer/acquisition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace mimi {
namespace {

MaternKernel kernel(std::vector<bool> periodic, double length, double noise = 1e-6) {
  MaternKernel k;
  k.length_scales = Eigen::VectorXd::Constant(static_cast<int>(periodic.size()), length);
  k.amplitude = 1.0;
  k.noise = noise;
  k.periodic = periodic;
  return k;
}

constexpr AcquisitionKind kAll[] = {AcquisitionKind::kExpectedImprovement,
                                    AcquisitionKind::kProbabilityOfImprovement,
                                    AcquisitionKind::kLowerConfidenceBound};

TEST(Acquisition, ClosedFormsFarFromTheData) {
  // One observation y = 0 (unnormalised): far from it the posterior is N(0, 1) and best = 0.
  Eigen::MatrixXd X(1, 1);
  X << 0.0;
  GaussianProcess gp;
  gp.fit(X, Eigen::VectorXd::Zero(1), kernel({false}, 0.01), false);
  Eigen::VectorXd far(1);
  far << 0.9;
  const AcquisitionParams p;  // xi 0.01, kappa 1.96
  const double z = -0.01;
  const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
  const double cdf = 0.5 * std::erfc(-z / std::sqrt(2.0));
  EXPECT_NEAR(acquisition_value(AcquisitionKind::kExpectedImprovement, gp, far, p), z * cdf + pdf,
              1e-9);
  EXPECT_NEAR(acquisition_value(AcquisitionKind::kProbabilityOfImprovement, gp, far, p), cdf, 1e-9);
  EXPECT_NEAR(acquisition_value(AcquisitionKind::kLowerConfidenceBound, gp, far, p), 1.96, 1e-9);
}

TEST(Acquisition, RewardIsMaximised) {
  // Two observations: reward 1 at u = 0.2, reward -1 at u = 0.8. Every acquisition prefers the
  // neighbourhood of the good one.
  Eigen::MatrixXd X(1, 2);
  X << 0.2, 0.8;
  Eigen::VectorXd y(2);
  y << 1.0, -1.0;
  GaussianProcess gp;
  gp.fit(X, y, kernel({false}, 0.3, 1e-4));
  Eigen::VectorXd good(1), bad(1);
  good << 0.25;
  bad << 0.75;
  for (AcquisitionKind kind : kAll)
    EXPECT_GT(acquisition_value(kind, gp, good, {}), acquisition_value(kind, gp, bad, {}))
        << acquisition_name(kind);
}

TEST(Acquisition, GradientsMatchFiniteDifferences) {
  Eigen::MatrixXd X(2, 5);
  X << 0.1, 0.4, 0.8, 0.95, 0.5,  //
      0.2, 0.9, 0.5, 0.1, 0.5;
  Eigen::VectorXd y(5);
  y << 0.3, -1.0, 0.5, 2.0, 0.0;
  GaussianProcess gp;
  gp.fit(X, y, kernel({true, false}, 0.3, 1e-3));
  for (AcquisitionKind kind : kAll) {
    for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.97, 0.2), Eigen::Vector2d(0.6, 0.7)}) {
      Eigen::VectorXd grad;
      acquisition_value(kind, gp, x, {}, &grad);
      const double h = 1e-6;
      for (int i = 0; i < 2; ++i) {
        Eigen::VectorXd xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        const double fd =
            (acquisition_value(kind, gp, xp, {}) - acquisition_value(kind, gp, xm, {})) / (2 * h);
        EXPECT_NEAR(grad[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << acquisition_name(kind);
      }
    }
  }
}

TEST(Acquisition, MaximiserFindsThePeakAndStaysInTheBox) {
  // Rewards of -(u - 0.63)^2 on a coarse grid: LCB's maximum is close to 0.63.
  Eigen::MatrixXd X(1, 6);
  Eigen::VectorXd y(6);
  for (int c = 0; c < 6; ++c) {
    X(0, c) = c / 5.0;
    y[c] = -std::pow(X(0, c) - 0.63, 2);
  }
  GaussianProcess gp;
  gp.fit(X, y, kernel({false}, 0.5, 1e-6));
  std::mt19937_64 rng(2);
  AcquisitionParams p;
  p.kappa = 0.0;  // pure exploitation: the maximiser of the posterior mean
  const AcquisitionMaximum m =
      maximize_acquisition(AcquisitionKind::kLowerConfidenceBound, gp, p, {200, 3}, rng);
  EXPECT_NEAR(m.u[0], 0.63, 0.02);
  // Local refinement improves on the best random candidate.
  Eigen::VectorXd grad;
  acquisition_value(AcquisitionKind::kLowerConfidenceBound, gp, m.u, p, &grad);
  EXPECT_NEAR(grad[0], 0.0, 1e-3);

  for (AcquisitionKind kind : kAll) {
    const AcquisitionMaximum mk = maximize_acquisition(kind, gp, {}, {100, 5}, rng);
    EXPECT_TRUE(mk.u.allFinite());
    EXPECT_GE(mk.u[0], 0.0);
    EXPECT_LE(mk.u[0], 1.0);
  }
}

TEST(Acquisition, PeriodicMaximiserCrossesTheSeam) {
  // The best rewards sit just either side of u = 0 == 1; the mean peaks on the seam.
  Eigen::MatrixXd X(1, 5);
  X << 0.97, 0.2, 0.5, 0.7, 0.05;
  Eigen::VectorXd y(5);
  for (int c = 0; c < 5; ++c) y[c] = std::cos(2 * std::numbers::pi * (X(0, c) - 0.005));
  GaussianProcess gp;
  gp.fit(X, y, kernel({true}, 0.3, 1e-6));
  AcquisitionParams p;
  p.kappa = 0.0;
  std::mt19937_64 rng(4);
  // Few candidates, so the refinement has to walk across the seam from wherever it starts.
  const AcquisitionMaximum m =
      maximize_acquisition(AcquisitionKind::kLowerConfidenceBound, gp, p, {20, 20}, rng);
  EXPECT_GE(m.u[0], 0.0);
  EXPECT_LT(m.u[0], 1.0);
  const double seam_distance = std::min(m.u[0], 1.0 - m.u[0]);
  EXPECT_LT(std::abs(seam_distance - 0.005), 0.02) << m.u[0];
}

TEST(Acquisition, UniformDrawsAreInTheUnitInterval) {
  std::mt19937_64 rng(9);
  double lo = 1, hi = 0, sum = 0;
  for (int k = 0; k < 10000; ++k) {
    const double u = uniform01(rng);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(sum / 10000, 0.5, 0.01);
}

}  // namespace
}  // namespace mimi
