#include "optimizer/gaussian_process.h"

#include <LBFGSB.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace mimi {

double cholesky_with_jitter(const Eigen::MatrixXd& K, Eigen::LLT<Eigen::MatrixXd>& llt) {
  llt.compute(K);
  if (llt.info() == Eigen::Success) return 0.0;
  const int n = static_cast<int>(K.rows());
  const double base = std::max(K.diagonal().mean(), 1e-300);
  for (double jitter = 1e-10 * base; jitter < 1e6 * base; jitter *= 10.0) {
    llt.compute(K + jitter * Eigen::MatrixXd::Identity(n, n));
    if (llt.info() == Eigen::Success) return jitter;
  }
  throw std::runtime_error(
      "Gaussian process: kernel matrix is not positive-definite even with jitter");
}

namespace {

// The likelihood from precomputed squared offsets, so an L-BFGS-B iteration does not redo them.
// theta = [log l_1 .. log l_d, log amplitude, log noise].
double lml_from_offsets(const std::vector<Eigen::MatrixXd>& sq, const Eigen::VectorXd& y,
                        const Eigen::VectorXd& theta, Eigen::VectorXd* grad) {
  const int n = static_cast<int>(y.size());
  const int d = static_cast<int>(sq.size());
  const Eigen::ArrayXd inv_l2 = (-2.0 * theta.head(d)).array().exp();
  const double amplitude = std::exp(theta[d]);
  const double noise = std::exp(theta[d + 1]);

  Eigen::MatrixXd r2 = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < d; ++i) r2 += inv_l2[i] * sq[i];
  const Eigen::ArrayXXd r = r2.array().sqrt();
  const double s5 = std::sqrt(5.0);
  const Eigen::ArrayXXd e = (-s5 * r).exp();
  const Eigen::ArrayXXd signal = amplitude * (1.0 + s5 * r + (5.0 / 3.0) * r.square()) * e;
  Eigen::MatrixXd K = signal.matrix();
  K.diagonal().array() += noise;

  Eigen::LLT<Eigen::MatrixXd> llt;
  cholesky_with_jitter(K, llt);
  const Eigen::VectorXd alpha = llt.solve(y);
  const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  const double lml =
      -0.5 * y.dot(alpha) - 0.5 * log_det - 0.5 * n * std::log(2.0 * std::numbers::pi);

  if (grad) {
    // d lml / d theta_j = 1/2 tr((alpha alpha^T - K^-1) dK/dtheta_j).
    const Eigen::MatrixXd W =
        alpha * alpha.transpose() - llt.solve(Eigen::MatrixXd::Identity(n, n));
    // dK/dlog l_i = amplitude g(r) o_i^2 / l_i^2 with g = (5/3)(1 + sqrt5 r) e^(-sqrt5 r).
    const Eigen::ArrayXXd M = W.array() * (amplitude * (5.0 / 3.0) * (1.0 + s5 * r) * e);
    grad->resize(d + 2);
    for (int i = 0; i < d; ++i) (*grad)[i] = 0.5 * inv_l2[i] * (M * sq[i].array()).sum();
    (*grad)[d] = 0.5 * (W.array() * signal).sum();
    (*grad)[d + 1] = 0.5 * noise * W.trace();
  }
  return lml;
}

// -lml for LBFGSpp, remembering the best point seen: a line search that gives up (LBFGSpp throws)
// still leaves a usable answer.
struct NegativeLml {
  const std::vector<Eigen::MatrixXd>& sq;
  const Eigen::VectorXd& y;
  double best_value = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_theta;

  double operator()(const Eigen::VectorXd& theta, Eigen::VectorXd& grad) {
    const double lml = lml_from_offsets(sq, y, theta, &grad);
    grad = -grad;
    if (!std::isfinite(lml) || !grad.allFinite()) {
      grad.setZero();
      return std::numeric_limits<double>::max();
    }
    if (-lml < best_value) {
      best_value = -lml;
      best_theta = theta;
    }
    return -lml;
  }
};

double uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // same on every platform
  return lo + u * (hi - lo);
}

}  // namespace

double log_marginal_likelihood(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                               const MaternKernel& kernel, Eigen::VectorXd* grad) {
  return lml_from_offsets(squared_offsets(X, kernel.periodic), y, kernel.log_params(), grad);
}

MaternKernel fit_hyperparameters(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                 const MaternKernel& start, int restarts, std::mt19937_64& rng,
                                 const HyperparameterBounds& b) {
  const int d = static_cast<int>(X.rows());
  Eigen::VectorXd lo(d + 2), hi(d + 2);
  lo << Eigen::VectorXd::Constant(d, std::log(b.min_length)), std::log(b.min_amplitude),
      std::log(b.min_noise);
  hi << Eigen::VectorXd::Constant(d, std::log(b.max_length)), std::log(b.max_amplitude),
      std::log(b.max_noise);

  const std::vector<Eigen::MatrixXd> sq = squared_offsets(X, start.periodic);
  NegativeLml objective{sq, y, std::numeric_limits<double>::infinity(), {}};
  LBFGSpp::LBFGSBParam<double> param;
  param.epsilon = 1e-5;
  param.max_iterations = 60;
  LBFGSpp::LBFGSBSolver<double> solver(param);

  // Always draw the restarts, even if a start fails, so the generator advances the same way.
  std::vector<Eigen::VectorXd> starts = {start.log_params().cwiseMax(lo).cwiseMin(hi)};
  for (int k = 0; k < restarts; ++k) {
    Eigen::VectorXd theta(d + 2);
    for (int j = 0; j < d + 2; ++j) theta[j] = uniform(rng, lo[j], hi[j]);
    starts.push_back(theta);
  }
  for (Eigen::VectorXd theta : starts) {
    double fx = 0.0;
    try {
      solver.minimize(objective, theta, fx, lo, hi);
    } catch (const std::exception&) {
      // Line search stalled: the best point evaluated so far is kept by the objective.
    }
  }
  MaternKernel best = start;
  best.set_log_params(objective.best_theta.size() ? objective.best_theta : starts[0]);
  return best;
}

void normalization(const Eigen::VectorXd& y, double& offset, double& scale) {
  offset = y.size() ? y.mean() : 0.0;
  double sd = y.size() ? std::sqrt((y.array() - offset).square().mean()) : 0.0;
  if (!std::isfinite(offset) || !std::isfinite(sd)) {
    // Squaring (or summing) huge targets overflowed: compute on y / max|y| instead. Only then, so
    // that the targets of a study keep the exact arithmetic their recordings were made with.
    const double m = y.cwiseAbs().maxCoeff();
    const auto z = y.array() / m;
    offset = m * z.mean();
    sd = m * std::sqrt((z - z.mean()).square().mean());
  }
  scale = sd > 1e-12 * std::max(1.0, std::abs(offset)) ? sd : 1.0;
}

void GaussianProcess::fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                          const MaternKernel& kernel, bool normalize) {
  if (X.cols() != y.size() || X.rows() != kernel.dims())
    throw std::invalid_argument("Gaussian process: inputs and targets do not match");
  if (normalize) {
    normalization(y, y_offset_, y_scale_);
  } else {
    y_offset_ = 0.0;
    y_scale_ = 1.0;
  }
  X_ = X;
  y_ = (y.array() - y_offset_) / y_scale_;
  kernel_ = kernel;
  condition();
}

void GaussianProcess::fit_optimized(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                    const MaternKernel& start, int restarts, std::mt19937_64& rng,
                                    const HyperparameterBounds& bounds) {
  if (X.cols() != y.size() || X.rows() != start.dims())
    throw std::invalid_argument("Gaussian process: inputs and targets do not match");
  normalization(y, y_offset_, y_scale_);
  X_ = X;
  y_ = (y.array() - y_offset_) / y_scale_;
  kernel_ = fit_hyperparameters(X_, y_, start, restarts, rng, bounds);
  condition();
}

void GaussianProcess::condition() {
  jitter_ = cholesky_with_jitter(kernel_.gram(X_), llt_);
  alpha_ = llt_.solve(y_);
  // Posterior mean at the observations: K_signal alpha = y - (noise + jitter) alpha.
  best_ = (y_ - (kernel_.noise + jitter_) * alpha_).maxCoeff();
}

GpPrediction GaussianProcess::predict(const Eigen::VectorXd& x) const {
  double mean = 0.0, std = 0.0;
  predict_normalized(x, mean, std);
  return {y_offset_ + y_scale_ * mean, y_scale_ * std};
}

void GaussianProcess::predict_normalized(const Eigen::VectorXd& x, double& mean, double& std,
                                         Eigen::VectorXd* dmean, Eigen::VectorXd* dstd) const {
  const Eigen::VectorXd k = kernel_.cross(X_, x);
  const Eigen::VectorXd v = llt_.solve(k);  // K^-1 k
  mean = k.dot(alpha_);
  const double var = std::max(kernel_.amplitude - k.dot(v), 0.0);
  std = std::sqrt(var);
  if (dmean || dstd) {
    const Eigen::MatrixXd J = kernel_.cross_gradient(X_, x);
    if (dmean) *dmean = J.transpose() * alpha_;
    // d var = -2 J^T K^-1 k; at var = 0 (on a noiseless observation) std has no gradient.
    if (dstd)
      *dstd = std > 1e-12 ? Eigen::VectorXd(-(J.transpose() * v) / std)
                          : Eigen::VectorXd::Zero(x.size());
  }
}

void GaussianProcess::predict_normalized(const Eigen::MatrixXd& U, Eigen::VectorXd& mean,
                                         Eigen::VectorXd& std) const {
  const Eigen::Index m = U.cols();
  mean.resize(m);
  std.resize(m);
  // Blocks of candidates keep the temporaries small (cache-sized, and below malloc's mmap
  // threshold: whole-batch temporaries cost more in page faults than in arithmetic).
  constexpr Eigen::Index kBlock = 128;
  for (Eigen::Index c0 = 0; c0 < m; c0 += kBlock) {
    const Eigen::Index b = std::min(kBlock, m - c0);
    Eigen::MatrixXd Ks = kernel_.cross_matrix(X_, U.middleCols(c0, b));
    mean.segment(c0, b).noalias() = Ks.transpose() * alpha_;
    llt_.matrixL().solveInPlace(Ks);  // k^T K^-1 k = |L^-1 k|^2
    std.segment(c0, b) =
        (kernel_.amplitude - Ks.colwise().squaredNorm().transpose().array()).max(0.0).sqrt();
  }
}

}  // namespace mimi
