// From recorded episodes to the estimator's samples (x_t, s_t, s_{t+Delta}), the 90/10 split, and
// per-feature standardisation fitted on the training split.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimator/rng.h"

namespace mimi {

// One recorded episode. Row t of `commands` is the command given at step t; row t of `states` is
// the state before step t, and the last row the final state. The state features are the task's
// (cursor: position; lander: x, y, angle).
struct EpisodeData {
  Eigen::MatrixXf commands;  // steps x dx
  Eigen::MatrixXf states;    // (steps + 1) x ds
};

// The time offset: s_{t+steps} (within the episode), or the episode's final state.
struct Delta {
  int steps = 1;
  bool to_end = false;
  static Delta end() { return {0, true}; }
};
// "end" or a positive integer; throws std::invalid_argument otherwise.
Delta parse_delta(const std::string& text);
std::string to_string(Delta d);

// Samples as columns: x is dx x n, s and s_next are ds x n.
struct TransitionSet {
  Eigen::MatrixXf x, s, s_next;
  long size() const { return x.cols(); }
};

// Pairs every step t of each episode with s_{t+Delta} (steps without one are dropped; Delta = end
// pairs all of them with the final state). Throws std::invalid_argument naming the episode and
// step for inconsistent shapes or NaN/Inf.
TransitionSet build_transitions(const std::vector<EpisodeData>& episodes, Delta delta);

// Throws std::invalid_argument naming the first non-finite sample.
void check_finite(const TransitionSet& data);

// Per-feature affine map to zero mean and unit variance (constant features are only centred).
struct Standardizer {
  Eigen::VectorXf mean, inv_std;
};
Standardizer fit_standardizer(const Eigen::MatrixXf& features);
void apply_standardizer(const Standardizer& st, Eigen::MatrixXf& features);

struct SplitSets {
  TransitionSet train, val;
};
// Number of validation samples for n samples (n - floor(train_fraction * n)).
long validation_size(long n, double train_fraction);
// Random split (a shuffle of the samples), each feature block standardised with statistics of the
// training split. Throws std::invalid_argument when the validation split would hold fewer than
// min_val samples or the training split fewer than 2.
SplitSets split_and_standardize(const TransitionSet& data, double train_fraction, long min_val,
                                std::mt19937_64& rng);

}  // namespace mimi
