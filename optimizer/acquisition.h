// Acquisition functions and their maximisation over the unit cube.
//
// MIMI maximises the reward, so every acquisition here is written for maximisation and is itself
// maximised. skopt minimises y = -reward; the correspondence is exact:
//   EI  = E[max(0, mu - best - xi)]          (skopt: E[max(0, y_min - xi - mu_y)])
//   PI  = P(f > best + xi)                   (skopt: P(y < y_min - xi))
//   LCB = mu + kappa sigma, maximised        (skopt: mu_y - kappa sigma, minimised)
// with best the largest observed reward. As in skopt, xi is in the units of the reward.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>

#include "optimizer/gaussian_process.h"

namespace mimi {

enum class AcquisitionKind {
  kExpectedImprovement,
  kProbabilityOfImprovement,
  kLowerConfidenceBound
};

// "ei", "pi", "lcb".
const char* acquisition_name(AcquisitionKind kind);

struct AcquisitionParams {
  double xi = 0.01;     // EI / PI: improvement demanded over the incumbent, in reward units
  double kappa = 1.96;  // LCB: weight of the posterior std
};

// Value at the unit-cube point u (larger is better) and its gradient when grad is not null.
double acquisition_value(AcquisitionKind kind, const GaussianProcess& gp, const Eigen::VectorXd& u,
                         const AcquisitionParams& params, Eigen::VectorXd* grad = nullptr);

struct AcquisitionSearch {
  int n_candidates = 1000;  // uniform random candidates scored first
  int n_local = 5;          // best candidates refined by bounded L-BFGS-B
};

struct AcquisitionMaximum {
  Eigen::VectorXd u;  // in the unit cube; periodic coordinates wrapped into [0, 1)
  double value = 0.0;
};

// Maximises the acquisition: scores random candidates, refines the best few with L-BFGS-B
// (plain coordinates bounded to [0, 1]; periodic ones move freely and are wrapped afterwards).
AcquisitionMaximum maximize_acquisition(AcquisitionKind kind, const GaussianProcess& gp,
                                        const AcquisitionParams& params,
                                        const AcquisitionSearch& search, std::mt19937_64& rng);

// A uniform double in [0, 1) from 53 bits of the generator: the same on every platform, which
// std::uniform_real_distribution does not promise.
double uniform01(std::mt19937_64& rng);

}  // namespace mimi
