#include "optimizer/gaussian_process.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace mimi {
namespace {

double matern(double r) {
  return (1 + std::sqrt(5.0) * r + 5.0 * r * r / 3.0) * std::exp(-std::sqrt(5.0) * r);
}

MaternKernel kernel_1d(double length, double amplitude, double noise, bool periodic = false) {
  MaternKernel k;
  k.length_scales = Eigen::VectorXd::Constant(1, length);
  k.amplitude = amplitude;
  k.noise = noise;
  k.periodic = {periodic};
  return k;
}

TEST(GaussianProcess, PosteriorMatchesTheTwoPointClosedForm) {
  // Observations y = (1, -1) at u = 0 and 0.5; l = 0.5, amplitude 2, noise 0.1; prediction at 0.1.
  Eigen::MatrixXd X(1, 2);
  X << 0.0, 0.5;
  Eigen::VectorXd y(2);
  y << 1.0, -1.0;
  GaussianProcess gp;
  gp.fit(X, y, kernel_1d(0.5, 2.0, 0.1), /*normalize=*/false);

  const double a = 2.1, b = 2.0 * matern(1.0);  // K = [[a, b], [b, a]]
  const double k1 = 2.0 * matern(0.2), k2 = 2.0 * matern(0.8);
  const double det = a * a - b * b;
  // K^-1 = [[a, -b], [-b, a]] / det.
  const double mean = (k1 * (a * 1 - b * -1) + k2 * (-b * 1 + a * -1)) / det;
  const double var = 2.0 - (a * k1 * k1 - 2 * b * k1 * k2 + a * k2 * k2) / det;

  Eigen::VectorXd x(1);
  x << 0.1;
  const GpPrediction p = gp.predict(x);
  EXPECT_NEAR(p.mean, mean, 1e-12);
  EXPECT_NEAR(p.std, std::sqrt(var), 1e-12);
  EXPECT_EQ(gp.jitter(), 0.0);
}

TEST(GaussianProcess, SingleObservationClosedForm) {
  Eigen::MatrixXd X(1, 1);
  X << 0.3;
  Eigen::VectorXd y(1);
  y << 0.8;
  GaussianProcess gp;
  gp.fit(X, y, kernel_1d(0.2, 1.5, 0.5), false);
  const GpPrediction at = gp.predict(X.col(0));
  EXPECT_NEAR(at.mean, 1.5 / 2.0 * 0.8, 1e-14);
  EXPECT_NEAR(at.std, std::sqrt(1.5 - 1.5 * 1.5 / 2.0), 1e-14);
  // Far away the posterior is the prior.
  Eigen::VectorXd far(1);
  far << 50.0;
  EXPECT_NEAR(gp.predict(far).mean, 0.0, 1e-12);
  EXPECT_NEAR(gp.predict(far).std, std::sqrt(1.5), 1e-12);
}

TEST(GaussianProcess, NormalisationMapsPredictionsBackToRewardUnits) {
  Eigen::MatrixXd X(1, 3);
  X << 0.1, 0.5, 0.9;
  Eigen::VectorXd y(3);
  y << 10.0, 14.0, 12.0;
  const MaternKernel k = kernel_1d(0.3, 1.0, 0.01);
  GaussianProcess raw, norm;
  const double offset = 12.0, scale = std::sqrt(8.0 / 3.0);
  raw.fit(X, (y.array() - offset) / scale, k, false);
  norm.fit(X, y, k, true);
  EXPECT_NEAR(norm.y_offset(), offset, 1e-12);
  EXPECT_NEAR(norm.y_scale(), scale, 1e-12);
  Eigen::VectorXd x(1);
  x << 0.37;
  EXPECT_NEAR(norm.predict(x).mean, offset + scale * raw.predict(x).mean, 1e-12);
  EXPECT_NEAR(norm.predict(x).std, scale * raw.predict(x).std, 1e-12);
}

TEST(GaussianProcess, ConstantTargetsKeepUnitScale) {
  double offset = 0, scale = 0;
  normalization(Eigen::VectorXd::Constant(4, 7.5), offset, scale);
  EXPECT_EQ(offset, 7.5);
  EXPECT_EQ(scale, 1.0);
}

TEST(GaussianProcess, HugeTargetsNormaliseWithoutOverflow) {
  double offset = 0, scale = 0;
  Eigen::VectorXd y(4);
  y << 1.7e308, -1.7e308, 1.7e308, -1.7e308;  // their squares and their sum overflow
  normalization(y, offset, scale);
  EXPECT_EQ(offset, 0.0);
  EXPECT_NEAR(scale / 1.7e308, 1.0, 1e-12);
  Eigen::MatrixXd X(1, 4);
  X << 0.1, 0.4, 0.6, 0.9;
  GaussianProcess gp;
  gp.fit(X, y, kernel_1d(0.3, 1.0, 0.01), true);
  EXPECT_TRUE(std::isfinite(gp.predict(Eigen::VectorXd::Constant(1, 0.5)).mean));
}

TEST(GaussianProcess, LogMarginalLikelihoodOfOnePoint) {
  Eigen::MatrixXd X(1, 1);
  X << 0.4;
  Eigen::VectorXd y(1);
  y << 0.7;
  const double s = 1.2 + 0.3;
  const double expected =
      -0.5 * 0.49 / s - 0.5 * std::log(s) - 0.5 * std::log(2 * std::numbers::pi);
  EXPECT_NEAR(log_marginal_likelihood(X, y, kernel_1d(0.2, 1.2, 0.3)), expected, 1e-13);
}

TEST(GaussianProcess, LogMarginalLikelihoodGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd X(3, 9);
  for (int c = 0; c < X.cols(); ++c)
    for (int i = 0; i < 3; ++i) X(i, c) = u(rng);
  Eigen::VectorXd y(9);
  for (int c = 0; c < 9; ++c) y[c] = std::sin(6 * X(0, c)) + X(1, c) - 0.5 + 0.1 * u(rng);
  MaternKernel k;
  k.periodic = {false, true, false};
  k.length_scales = Eigen::Vector3d(0.3, 0.15, 1.7);
  k.amplitude = 0.8;
  k.noise = 0.05;

  Eigen::VectorXd grad;
  log_marginal_likelihood(X, y, k, &grad);
  const Eigen::VectorXd theta = k.log_params();
  const double h = 1e-6;
  for (int j = 0; j < theta.size(); ++j) {
    MaternKernel kp = k, km = k;
    Eigen::VectorXd tp = theta, tm = theta;
    tp[j] += h;
    tm[j] -= h;
    kp.set_log_params(tp);
    km.set_log_params(tm);
    const double fd =
        (log_marginal_likelihood(X, y, kp) - log_marginal_likelihood(X, y, km)) / (2 * h);
    EXPECT_NEAR(grad[j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "hyperparameter " << j;
  }
}

TEST(GaussianProcess, JitterGrowsUntilCholeskySucceeds) {
  // Symmetric, indefinite by a rounding error: no Cholesky without help.
  Eigen::Matrix2d K;
  K << 1.0, 1.0 + 1e-12, 1.0 + 1e-12, 1.0;
  Eigen::LLT<Eigen::MatrixXd> llt;
  const double jitter = cholesky_with_jitter(K, llt);
  EXPECT_GT(jitter, 0.0);
  EXPECT_LT(jitter, 1e-6);
  EXPECT_EQ(llt.info(), Eigen::Success);

  // Every point observed three times and no noise term: an exactly singular kernel matrix.
  Eigen::MatrixXd X(1, 30);
  Eigen::VectorXd y(30);
  for (int c = 0; c < 30; ++c) {
    X(0, c) = (c % 10) / 9.0;
    y[c] = std::cos(3 * X(0, c));
  }
  GaussianProcess gp;
  gp.fit(X, y, kernel_1d(0.5, 1.0, 0.0));
  EXPECT_GT(gp.jitter(), 0.0);
  Eigen::VectorXd x(1);
  for (double v : {0.0, 0.123, 0.5, 1.0}) {
    x << v;
    const GpPrediction p = gp.predict(x);
    EXPECT_TRUE(std::isfinite(p.mean) && std::isfinite(p.std) && p.std >= 0.0);
    EXPECT_NEAR(p.mean, std::cos(3 * v), 0.05);
  }
}

TEST(GaussianProcess, HyperparameterFitRaisesTheLikelihoodAndStaysInBounds) {
  std::mt19937_64 data(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  Eigen::MatrixXd X(2, 25);
  Eigen::VectorXd y(25);
  for (int c = 0; c < 25; ++c) {
    X(0, c) = (c % 5) / 4.0;
    X(1, c) = (c / 5) / 4.0;
    y[c] = std::sin(4 * X(0, c)) + noise(data);  // depends on the first coordinate only
  }
  double offset, scale;
  normalization(y, offset, scale);
  const Eigen::VectorXd yn = (y.array() - offset) / scale;
  MaternKernel start;
  start.periodic = {false, false};
  start.length_scales = Eigen::Vector2d(0.5, 0.5);
  start.amplitude = 1.0;
  start.noise = 0.01;
  std::mt19937_64 rng(1), rng2(1);
  const HyperparameterBounds bounds;
  const MaternKernel fit = fit_hyperparameters(X, yn, start, 2, rng, bounds);
  EXPECT_GT(log_marginal_likelihood(X, yn, fit), log_marginal_likelihood(X, yn, start) + 1.0);
  EXPECT_GT(fit.length_scales[1], 2 * fit.length_scales[0]);  // the irrelevant input is smoother
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(fit.length_scales[i], bounds.min_length * (1 - 1e-12));
    EXPECT_LE(fit.length_scales[i], bounds.max_length * (1 + 1e-12));
  }
  EXPECT_GE(fit.noise, bounds.min_noise * (1 - 1e-12));
  // Same inputs, same generator state: the same hyperparameters.
  const MaternKernel again = fit_hyperparameters(X, yn, start, 2, rng2, bounds);
  EXPECT_EQ(again.log_params(), fit.log_params());
}

TEST(GaussianProcess, PeriodicPosteriorIsContinuousAcrossTheSeam) {
  Eigen::MatrixXd X(1, 4);
  X << 0.02, 0.3, 0.6, 0.95;
  Eigen::VectorXd y(4);
  y << 1.0, -0.5, 0.2, 0.9;
  GaussianProcess gp;
  gp.fit(X, y, kernel_1d(0.2, 1.0, 1e-4, /*periodic=*/true));
  Eigen::VectorXd a(1), b(1);
  a << 1e-9;
  b << 1.0 - 1e-9;
  EXPECT_NEAR(gp.predict(a).mean, gp.predict(b).mean, 1e-6);
  EXPECT_NEAR(gp.predict(a).std, gp.predict(b).std, 1e-6);
}

TEST(GaussianProcess, PredictionGradientsMatchFiniteDifferences) {
  Eigen::MatrixXd X(2, 5);
  X << 0.1, 0.4, 0.8, 0.95, 0.5,  //
      0.2, 0.9, 0.5, 0.1, 0.5;
  Eigen::VectorXd y(5);
  y << 0.3, -1.0, 0.5, 2.0, 0.0;
  MaternKernel k;
  k.periodic = {true, false};
  k.length_scales = Eigen::Vector2d(0.3, 0.4);
  k.amplitude = 1.1;
  k.noise = 1e-3;
  GaussianProcess gp;
  gp.fit(X, y, k);
  Eigen::VectorXd x(2);
  x << 0.97, 0.33;
  double m, s;
  Eigen::VectorXd dm, ds;
  gp.predict_normalized(x, m, s, &dm, &ds);
  const double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    double mp, sp, mm, sm;
    gp.predict_normalized(xp, mp, sp);
    gp.predict_normalized(xm, mm, sm);
    EXPECT_NEAR(dm[i], (mp - mm) / (2 * h), 1e-6);
    EXPECT_NEAR(ds[i], (sp - sm) / (2 * h), 1e-6);
  }
  // The batch path gives the same posterior.
  Eigen::MatrixXd U(2, 2);
  U.col(0) = x;
  U.col(1) = X.col(1);
  Eigen::VectorXd bm, bs;
  gp.predict_normalized(U, bm, bs);
  EXPECT_NEAR(bm[0], m, 1e-12);
  EXPECT_NEAR(bs[0], s, 1e-12);
}

}  // namespace
}  // namespace mimi
