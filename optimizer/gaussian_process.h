// Gaussian-process regression on the unit cube: exact posterior with a Matern 5/2 kernel,
// targets normalised to zero mean and unit spread, hyperparameters by maximum marginal likelihood.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <random>
#include <vector>

#include "optimizer/matern_kernel.h"

namespace mimi {

// Box for the hyperparameters, in the units the GP sees (unit-cube inputs, normalised targets).
// Shorter than 0.01 of the box, a length scale fits noise; longer than 20 it is a constant.
struct HyperparameterBounds {
  double min_length = 0.01, max_length = 20.0;
  double min_amplitude = 0.01, max_amplitude = 100.0;
  double min_noise = 1e-6, max_noise = 10.0;  // >= 1e-6 keeps duplicates and ties solvable
};

struct GpPrediction {
  double mean = 0.0;
  double std = 0.0;  // of the latent function: the white-noise term is not included
};

// Cholesky of K, adding jitter * I (1e-10 of the mean diagonal, growing tenfold) until it
// succeeds. Returns the jitter added (0 when K was fine as it is).
double cholesky_with_jitter(const Eigen::MatrixXd& K, Eigen::LLT<Eigen::MatrixXd>& llt);

// log p(y | X, kernel) of zero-mean targets y, and its gradient with respect to
// kernel.log_params() when grad is not null. X holds one point per column.
double log_marginal_likelihood(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                               const MaternKernel& kernel, Eigen::VectorXd* grad = nullptr);

// Maximises the log marginal likelihood with L-BFGS-B in log-hyperparameter space, from `start`
// (clamped into the bounds) and from `restarts` random points drawn with rng. Returns the best.
MaternKernel fit_hyperparameters(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                 const MaternKernel& start, int restarts, std::mt19937_64& rng,
                                 const HyperparameterBounds& bounds = {});

class GaussianProcess {
 public:
  // Conditions on the observations with fixed hyperparameters. With normalize, the targets are
  // shifted and scaled to zero mean and unit standard deviation first (a constant target keeps
  // scale 1); the kernel then describes the normalised targets.
  void fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const MaternKernel& kernel,
           bool normalize = true);
  // Normalises the targets, fits the hyperparameters (see fit_hyperparameters), conditions.
  void fit_optimized(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const MaternKernel& start,
                     int restarts, std::mt19937_64& rng, const HyperparameterBounds& bounds = {});

  // Posterior of the latent function at x, in the units of y.
  GpPrediction predict(const Eigen::VectorXd& x) const;
  // Posterior in normalised units, with the gradients of mean and std w.r.t. x when asked.
  void predict_normalized(const Eigen::VectorXd& x, double& mean, double& std,
                          Eigen::VectorXd* dmean = nullptr, Eigen::VectorXd* dstd = nullptr) const;
  // Posterior in normalised units at every column of U (fast path for many candidates).
  void predict_normalized(const Eigen::MatrixXd& U, Eigen::VectorXd& mean,
                          Eigen::VectorXd& std) const;

  const MaternKernel& kernel() const { return kernel_; }
  double jitter() const { return jitter_; }
  double y_offset() const { return y_offset_; }
  double y_scale() const { return y_scale_; }
  // The incumbent of the improvement-based acquisitions: the largest posterior mean at an
  // observed point (normalised). With noisy rewards the largest raw observation is mostly a lucky
  // draw, and improving on it sends EI and PI exploring where the model already knows better.
  double best_normalized() const { return best_; }
  int size() const { return static_cast<int>(X_.cols()); }

 private:
  void condition();

  MaternKernel kernel_;
  Eigen::MatrixXd X_;
  Eigen::VectorXd y_;  // normalised targets
  double y_offset_ = 0.0, y_scale_ = 1.0;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;  // K^-1 y
  double jitter_ = 0.0;
  double best_ = 0.0;
};

// Shift and scale that make y zero-mean with unit standard deviation (scale 1 if y is constant).
void normalization(const Eigen::VectorXd& y, double& offset, double& scale);

}  // namespace mimi
