#include "optimizer/acquisition.h"

#include <LBFGSB.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

namespace mimi {

const char* acquisition_name(AcquisitionKind kind) {
  switch (kind) {
    case AcquisitionKind::kExpectedImprovement:
      return "ei";
    case AcquisitionKind::kProbabilityOfImprovement:
      return "pi";
    case AcquisitionKind::kLowerConfidenceBound:
      return "lcb";
  }
  return "?";
}

double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

namespace {

double normal_pdf(double z) {
  return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
}
double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::numbers::sqrt2);
}

// The acquisition from the posterior (normalised units) and, if dmu is given, its gradient.
double acquisition_from_posterior(AcquisitionKind kind, double mu, double sigma, double best,
                                  double xi, double kappa, const Eigen::VectorXd* dmu,
                                  const Eigen::VectorXd* dsigma, Eigen::VectorXd* grad) {
  if (kind == AcquisitionKind::kLowerConfidenceBound) {
    if (grad) *grad = *dmu + kappa * *dsigma;
    return mu + kappa * sigma;
  }
  const double improvement = mu - best - xi;
  if (sigma < 1e-12) {  // no uncertainty left: the improvement is certain
    if (grad)
      *grad = (kind == AcquisitionKind::kExpectedImprovement && improvement > 0)
                  ? *dmu
                  : Eigen::VectorXd::Zero(dmu->size());
    if (kind == AcquisitionKind::kExpectedImprovement) return std::max(improvement, 0.0);
    return improvement > 0 ? 1.0 : 0.0;
  }
  const double z = improvement / sigma;
  if (kind == AcquisitionKind::kExpectedImprovement) {
    if (grad) *grad = normal_cdf(z) * *dmu + normal_pdf(z) * *dsigma;
    return improvement * normal_cdf(z) + sigma * normal_pdf(z);
  }
  if (grad) *grad = normal_pdf(z) / sigma * (*dmu - z * *dsigma);
  return normal_cdf(z);
}

// -acquisition for LBFGSpp, keeping the best point seen (LBFGSpp throws when a line search stalls).
struct NegativeAcquisition {
  AcquisitionKind kind;
  const GaussianProcess& gp;
  const AcquisitionParams& params;
  double best_value = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_u;

  double operator()(const Eigen::VectorXd& u, Eigen::VectorXd& grad) {
    const double value = acquisition_value(kind, gp, u, params, &grad);
    if (!std::isfinite(value) || !grad.allFinite()) {
      grad.setZero();
      return std::numeric_limits<double>::max();
    }
    if (value > best_value) {
      best_value = value;
      best_u = u;
    }
    grad = -grad;
    return -value;
  }
};

Eigen::VectorXd wrap_periodic(Eigen::VectorXd u, const std::vector<bool>& periodic) {
  for (int i = 0; i < u.size(); ++i) {
    if (periodic[i]) {
      u[i] -= std::floor(u[i]);
      if (u[i] >= 1.0) u[i] = 0.0;
    } else {
      u[i] = std::clamp(u[i], 0.0, 1.0);
    }
  }
  return u;
}

}  // namespace

double acquisition_value(AcquisitionKind kind, const GaussianProcess& gp, const Eigen::VectorXd& u,
                         const AcquisitionParams& params, Eigen::VectorXd* grad) {
  double mu = 0.0, sigma = 0.0;
  Eigen::VectorXd dmu, dsigma;
  gp.predict_normalized(u, mu, sigma, grad ? &dmu : nullptr, grad ? &dsigma : nullptr);
  return acquisition_from_posterior(kind, mu, sigma, gp.best_normalized(), params.xi / gp.y_scale(),
                                    params.kappa, grad ? &dmu : nullptr, grad ? &dsigma : nullptr,
                                    grad);
}

AcquisitionMaximum maximize_acquisition(AcquisitionKind kind, const GaussianProcess& gp,
                                        const AcquisitionParams& params,
                                        const AcquisitionSearch& search, std::mt19937_64& rng) {
  const int d = gp.kernel().dims();
  const std::vector<bool>& periodic = gp.kernel().periodic;
  const int m = std::max(search.n_candidates, 1);

  Eigen::MatrixXd U(d, m);
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < d; ++i) U(i, c) = uniform01(rng);
  Eigen::VectorXd mu, sigma;
  gp.predict_normalized(U, mu, sigma);
  const double best = gp.best_normalized(), xi = params.xi / gp.y_scale();
  std::vector<double> score(m);
  for (int c = 0; c < m; ++c) {
    score[c] = acquisition_from_posterior(kind, mu[c], sigma[c], best, xi, params.kappa, nullptr,
                                          nullptr, nullptr);
    if (!std::isfinite(score[c])) score[c] = -std::numeric_limits<double>::infinity();
  }
  std::vector<int> order(m);
  std::iota(order.begin(), order.end(), 0);
  const int n_local = std::clamp(search.n_local, 0, m);
  std::partial_sort(
      order.begin(), order.begin() + std::max(n_local, 1), order.end(),
      [&](int a, int b) { return score[a] > score[b] || (score[a] == score[b] && a < b); });

  AcquisitionMaximum result{U.col(order[0]), score[order[0]]};
  // Periodic coordinates get room on both sides so the search can cross the seam.
  Eigen::VectorXd lo(d), hi(d);
  for (int i = 0; i < d; ++i) {
    lo[i] = periodic[i] ? -1.0 : 0.0;
    hi[i] = periodic[i] ? 2.0 : 1.0;
  }
  LBFGSpp::LBFGSBParam<double> param;
  param.epsilon = 1e-6;
  param.max_iterations = 50;
  LBFGSpp::LBFGSBSolver<double> solver(param);
  for (int k = 0; k < n_local; ++k) {
    NegativeAcquisition objective{kind, gp, params, -std::numeric_limits<double>::infinity(), {}};
    Eigen::VectorXd u = U.col(order[k]);
    double fx = 0.0;
    try {
      solver.minimize(objective, u, fx, lo, hi);
    } catch (const std::exception&) {
      // The best point the line search reached is kept by the objective.
    }
    if (objective.best_u.size() && objective.best_value > result.value) {
      result.u = objective.best_u;
      result.value = objective.best_value;
    }
  }
  result.u = wrap_periodic(result.u, periodic);
  return result;
}

}  // namespace mimi
