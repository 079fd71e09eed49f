// Test functions for the optimizer, all maximised, shared by its tests and `mimi bench optimizer`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "optimizer/bayes_optimizer.h"

namespace mimi {

struct BenchmarkProblem {
  ParamSpace space;
  std::function<double(const Eigen::VectorXd&)> value;  // noiseless
  double best_value;
  double noise_sd;  // added to every evaluation
};

// The angle function cos(theta) + 0.5 cos(2 theta): optimum 1.5 at theta = 0 == 2 pi,
// observed with noise sd 0.1.
BenchmarkProblem angle_problem();
// -Branin on [-5, 10] x [0, 15].
BenchmarkProblem branin_problem();
// A rippled bowl on [-1, 1]^8 with its top off-centre (8 plain weights, like the lander's).
BenchmarkProblem eight_d_problem();

// Simple regret after n noisy evaluations: the optimum minus the true value at the best observed
// point (skopt's res.x). With use_bo false the points are uniform random search.
double simple_regret(const BenchmarkProblem& p, bool use_bo, std::uint64_t seed, int n,
                     BayesOptions options = {});

}  // namespace mimi
