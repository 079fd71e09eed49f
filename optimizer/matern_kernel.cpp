#include "optimizer/matern_kernel.h"

#include <cmath>
#include <numbers>

namespace mimi {

namespace {
constexpr double kSqrt5 = 2.2360679774997896964;
}

double kernel_offset(double du, bool periodic) {
  return periodic ? std::sin(std::numbers::pi * du) / std::numbers::pi : du;
}

double kernel_offset_slope(double du, bool periodic) {
  return periodic ? std::cos(std::numbers::pi * du) : 1.0;
}

double matern52(double r) {
  return (1.0 + kSqrt5 * r + (5.0 / 3.0) * r * r) * std::exp(-kSqrt5 * r);
}

double matern52_slope_over_r(double r) {
  return (5.0 / 3.0) * (1.0 + kSqrt5 * r) * std::exp(-kSqrt5 * r);
}

Eigen::VectorXd MaternKernel::log_params() const {
  const int d = dims();
  Eigen::VectorXd theta(d + 2);
  theta.head(d) = length_scales.array().log();
  theta[d] = std::log(amplitude);
  theta[d + 1] = std::log(noise);
  return theta;
}

void MaternKernel::set_log_params(const Eigen::VectorXd& theta) {
  const int d = static_cast<int>(theta.size()) - 2;
  length_scales = theta.head(d).array().exp();
  amplitude = std::exp(theta[d]);
  noise = std::exp(theta[d + 1]);
}

double MaternKernel::operator()(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  double r2 = 0.0;
  for (int i = 0; i < dims(); ++i) {
    const double o = kernel_offset(a[i] - b[i], periodic[i]) / length_scales[i];
    r2 += o * o;
  }
  return amplitude * matern52(std::sqrt(r2));
}

Eigen::MatrixXd MaternKernel::gram(const Eigen::MatrixXd& X) const {
  const int n = static_cast<int>(X.cols());
  Eigen::MatrixXd K(n, n);
  for (int a = 0; a < n; ++a) {
    K(a, a) = amplitude + noise;
    for (int b = 0; b < a; ++b) K(a, b) = K(b, a) = (*this)(X.col(a), X.col(b));
  }
  return K;
}

Eigen::VectorXd MaternKernel::cross(const Eigen::MatrixXd& X, const Eigen::VectorXd& x) const {
  Eigen::VectorXd k(X.cols());
  for (int a = 0; a < X.cols(); ++a) k[a] = (*this)(X.col(a), x);
  return k;
}

Eigen::MatrixXd MaternKernel::cross_matrix(const Eigen::MatrixXd& X,
                                           const Eigen::MatrixXd& U) const {
  const Eigen::Index n = X.cols(), m = U.cols();
  Eigen::ArrayXXd r2 = Eigen::ArrayXXd::Zero(n, m);
  for (int i = 0; i < dims(); ++i) {
    // du(a, c) = U(i, c) - X(i, a)
    Eigen::ArrayXXd du =
        U.row(i).replicate(n, 1).array() - X.row(i).transpose().replicate(1, m).array();
    if (periodic[i]) du = (std::numbers::pi * du).sin() / std::numbers::pi;
    r2 += du.square() / (length_scales[i] * length_scales[i]);
  }
  const Eigen::ArrayXXd r = r2.sqrt();
  return (amplitude * (1.0 + kSqrt5 * r + (5.0 / 3.0) * r2) * (-kSqrt5 * r).exp()).matrix();
}

Eigen::MatrixXd MaternKernel::cross_gradient(const Eigen::MatrixXd& X,
                                             const Eigen::VectorXd& x) const {
  // k = amp f(r), dr/dx_i = o_i o_i' / (l_i^2 r), so dk/dx_i = -amp g(r) o_i o_i' / l_i^2.
  const int d = dims();
  Eigen::MatrixXd J(X.cols(), d);
  Eigen::VectorXd o(d), slope(d);
  for (int a = 0; a < X.cols(); ++a) {
    for (int i = 0; i < d; ++i) {
      const double du = x[i] - X(i, a);
      o[i] = kernel_offset(du, periodic[i]) / length_scales[i];
      slope[i] = kernel_offset_slope(du, periodic[i]) / length_scales[i];
    }
    const double g = amplitude * matern52_slope_over_r(o.norm());
    J.row(a) = (-g * o.array() * slope.array()).matrix().transpose();
  }
  return J;
}

std::vector<Eigen::MatrixXd> squared_offsets(const Eigen::MatrixXd& X,
                                             const std::vector<bool>& periodic) {
  const int n = static_cast<int>(X.cols());
  std::vector<Eigen::MatrixXd> out(X.rows(), Eigen::MatrixXd::Zero(n, n));
  for (int i = 0; i < X.rows(); ++i)
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < a; ++b) {
        const double o = kernel_offset(X(i, a) - X(i, b), periodic[i]);
        out[i](a, b) = out[i](b, a) = o * o;
      }
  return out;
}

}  // namespace mimi
