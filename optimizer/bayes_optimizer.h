// Bayesian optimisation with an ask/tell interface: MIMI's choice of the next interface.
//
// The reward is maximised. The first n_initial proposals are uniform random; after that a GP is
// fitted to all observations (hyperparameters warm-started from the previous fit, plus a few
// random restarts) and the proposal maximises an acquisition function: one of EI, PI, LCB picked
// uniformly per proposal ("random", the paper's choice and the default), a fixed one, or skopt's
// gp_hedge. The whole state serialises to JSON; a restored optimizer proposes exactly what the
// uninterrupted one would have.
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "optimizer/acquisition.h"
#include "optimizer/gaussian_process.h"
#include "optimizer/param_space.h"

namespace mimi {

enum class AcquisitionChoice { kRandom, kEI, kPI, kLCB, kHedge };

// "random", "ei", "pi", "lcb", "hedge"; parse throws std::invalid_argument on anything else.
const char* acquisition_choice_name(AcquisitionChoice choice);
AcquisitionChoice parse_acquisition_choice(const std::string& name);

struct BayesOptions {
  AcquisitionChoice acquisition = AcquisitionChoice::kRandom;
  int n_initial = 5;  // uniform random proposals before the GP takes over
  std::uint64_t seed = 0;
  AcquisitionParams acq;   // xi, kappa
  int n_candidates = 0;    // random candidates per acquisition maximisation; 0: 250 (d + 1)
  int n_local = 5;         // candidates refined by L-BFGS-B
  int gp_restarts = 2;     // random restarts of the likelihood maximisation (besides warm start)
  double hedge_eta = 1.0;  // gp_hedge learning rate
};

struct Observation {
  Eigen::VectorXd params;  // in the space's units, periodic coordinates canonical
  double reward = 0.0;
};

struct Proposal {
  Eigen::VectorXd params;   // inside the space's bounds, never NaN
  std::string acquisition;  // "initial" for the random design, else "ei", "pi" or "lcb"
  // GP posterior of the reward at params; nullopt before the first observation.
  std::optional<double> predicted_mean, predicted_std;
};

class BayesOptimizer {
 public:
  // Throws std::invalid_argument on an invalid space or options.
  BayesOptimizer(ParamSpace space, BayesOptions options);

  // The next point to evaluate. Advances the random generator (two asks give two proposals).
  Proposal ask();
  // Records an evaluation. Throws std::invalid_argument on a wrong size, a non-finite value, a
  // point outside the bounds (periodic coordinates are wrapped first), or a NaN/infinite reward.
  void tell(const Eigen::VectorXd& params, double reward);

  // Everything the next proposals depend on: space, options, observations, hyperparameters,
  // generator state, hedge gains.
  nlohmann::json to_json() const;
  // Throws std::invalid_argument naming the field at fault.
  static BayesOptimizer from_json(const nlohmann::json& state);

  const ParamSpace& space() const { return space_; }
  const BayesOptions& options() const { return options_; }
  const std::vector<Observation>& observations() const { return observations_; }
  // The best observation so far (throws std::logic_error when there is none).
  const Observation& best() const;
  // The GP over every observation with the hyperparameters of the last fit (the default kernel
  // before any), without refitting or touching the generator: what a dashboard draws. Throws
  // std::logic_error when there is no observation.
  GaussianProcess posterior() const;
  // The hyperparameters of the last fit (nullopt before the first).
  const std::optional<MaternKernel>& hyperparameters() const { return kernel_; }

 private:
  void observation_matrix(Eigen::MatrixXd& X,
                          Eigen::VectorXd& y) const;  // unit-cube columns, rewards
  GaussianProcess fit_gp();
  Proposal propose_with_gp(const GaussianProcess& gp);

  ParamSpace space_;
  BayesOptions options_;
  std::vector<Observation> observations_;
  std::optional<MaternKernel> kernel_;  // warm start of the next fit
  std::mt19937_64 rng_;
  // gp_hedge: cumulative gains of EI, PI, LCB and the three points the last ask chose among.
  std::array<double, 3> hedge_gains_{0.0, 0.0, 0.0};
  std::vector<Eigen::VectorXd> hedge_pending_;  // unit-cube points
};

}  // namespace mimi
