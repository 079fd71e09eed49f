// Fit the TUBA bound on the training split and score it on the validation split (paper Alg. 1).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "estimator/transition_dataset.h"

namespace mimi {

class ForkJoin;

// Every default is the paper's (DESIGN.md, "MI estimator").
struct EstimatorConfig {
  int hidden_layers = 2;  // of T and of a
  int hidden_units = 64;
  int batch_size = 64;  // capped at the training split's size
  int negatives = 32;   // per example, by in-batch shuffles of x
  int steps = 1000;     // Adam steps
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float adam_epsilon = 1e-8f;
  double train_fraction = 0.9;
  int validation_negatives = 32;    // shuffles of x within the validation split
  long min_validation_samples = 5;  // fewer and the data is refused
  // Each batch is cut into this many fixed shards that may run in parallel. The score depends on
  // it (summation order), never on the number of threads.
  int shards = 2;
  int threads = 1;  // threads inside one fit (ignored when a ForkJoin pool is passed)
};

// Throws std::invalid_argument for a setting out of range.
void check_config(const EstimatorConfig& config);

enum class FitStatus { ok, diverged, cancelled };

struct FitResult {
  FitStatus status = FitStatus::ok;
  double score = 0.0;        // nats: the bound averaged on the validation split (if ok)
  double train_bound = 0.0;  // the bound averaged over the last step's batch
  int steps_done = 0;
  long n_train = 0, n_val = 0;
  double seconds = 0.0;
  std::string message;  // why it diverged or stopped
};

// Where the time of one fit went (filled when passed to fit_and_score).
struct FitProfile {
  double prepare = 0;   // split, standardisation, allocation
  double batch = 0;     // sampling, gathers, T's first-layer parts, a forward
  double critic = 0;    // the shards: T forward + bound + T backward (parallel part)
  double update = 0;    // gradient sums, a backward, Adam, divergence checks
  double validate = 0;  // the score on the validation split
};

// Splits `data` (raw, unstandardised) with `seed`, fits and scores. The same data, config and seed
// give the same result bit for bit, whatever the number of threads. Checks `cancel` every step.
// Throws std::invalid_argument for bad data (NaN/Inf, too few samples) or config.
FitResult fit_and_score(const TransitionSet& data, const EstimatorConfig& config,
                        std::uint64_t seed, const std::atomic<bool>* cancel = nullptr,
                        ForkJoin* pool = nullptr, FitProfile* profile = nullptr);

const char* to_string(FitStatus s);

}  // namespace mimi
