// Matern 5/2 kernel with one length scale per dimension, an amplitude and a white-noise term.
//
// Inputs live in the unit cube (ParamSpace::to_unit). A periodic coordinate u (an angle scaled to
// [0, 1)) is embedded on a circle of circumference 1, and the kernel sees the chord between the
// two points instead of |u - u'|:
//
//     offset(du) = sin(pi * du) / pi        (chord length; ~du for small du, 0 again at du = 1)
//
// Why this is positive-definite: the chord is the Euclidean distance between the embedded points
// (cos 2 pi u, sin 2 pi u) / (2 pi). The kernel is therefore an ordinary Matern 5/2 kernel on the
// Euclidean embedding of every point (periodic coordinates mapped to a circle, each dimension
// scaled by its length scale), and Matern is positive-definite on any R^n. The geodesic
// ("wrapped") distance min(du, 1 - du) would not be: Matern 5/2 on the circle's geodesic metric
// is not positive-definite in general (Gneiting 2013), and a sum over wrapped images needs a
// truncation. Near du = 0 the chord equals du, so a length scale means the same thing on
// periodic and plain dimensions.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace mimi {

struct MaternKernel {
  Eigen::VectorXd length_scales;  // one per dimension, in unit-cube coordinates
  double amplitude = 1.0;         // signal variance sigma_f^2
  double noise = 1e-6;            // white-noise variance sigma_n^2 (added on the diagonal only)
  std::vector<bool> periodic;     // one flag per dimension

  int dims() const { return static_cast<int>(length_scales.size()); }

  // Log hyperparameters [log l_1 .. log l_d, log amplitude, log noise]: what the likelihood
  // maximisation works on (positive by construction, scale-free steps).
  Eigen::VectorXd log_params() const;
  void set_log_params(const Eigen::VectorXd& theta);

  // Signal covariance of two points (no noise term).
  double operator()(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  // Gram matrix of the columns of X, noise included on the diagonal.
  Eigen::MatrixXd gram(const Eigen::MatrixXd& X) const;
  // Signal covariances k(X_i, x) for every column X_i (no noise term).
  Eigen::VectorXd cross(const Eigen::MatrixXd& X, const Eigen::VectorXd& x) const;
  // Signal covariances between the columns of X (rows) and of U (columns), vectorised: the fast
  // path for scoring many candidates.
  Eigen::MatrixXd cross_matrix(const Eigen::MatrixXd& X, const Eigen::MatrixXd& U) const;
  // Jacobian of cross(X, x) with respect to x: row i is d k(X_i, x) / dx.
  Eigen::MatrixXd cross_gradient(const Eigen::MatrixXd& X, const Eigen::VectorXd& x) const;
};

// Per-dimension offset between two unit-cube coordinates (chord for periodic dimensions).
double kernel_offset(double du, bool periodic);
// d offset / d du.
double kernel_offset_slope(double du, bool periodic);

// Matern 5/2 profile f(r) = (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r) and
// g(r) = -f'(r) / r = (5 / 3) (1 + sqrt5 r) exp(-sqrt5 r), finite at r = 0.
double matern52(double r);
double matern52_slope_over_r(double r);

// Squared per-dimension offsets between all pairs of columns of X: out[i](a, b) = offset_i^2.
// They do not depend on the hyperparameters, so the likelihood maximisation computes them once.
std::vector<Eigen::MatrixXd> squared_offsets(const Eigen::MatrixXd& X,
                                             const std::vector<bool>& periodic);

}  // namespace mimi
