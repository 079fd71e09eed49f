// Scores averaged over K estimator seeds, optionally spread over threads, and the same work on a
// background thread that can be cancelled.
#pragma once

#include <atomic>
#include <cstdint>
#include <future>
#include <thread>
#include <vector>

#include "estimator/mi_estimator.h"

namespace mimi {

struct MultiSeedResult {
  std::vector<FitResult> fits;  // one per seed, seed first_seed + k
  double mean = 0.0;            // over the fits that finished ok (NaN if none)
  double std = 0.0;             // sample standard deviation (n - 1) over them; 0 for one
  int diverged = 0;
  bool cancelled = false;
  long n_train = 0, n_val = 0;
  double seconds = 0.0;
};

// The thread count to use for a request: requested if positive, else every core (at least 1),
// and never more than the cores.
int resolve_threads(int requested);

// Fits seeds first_seed .. first_seed + seeds - 1. With threads > 1 the seeds run concurrently
// (one fit per thread) when there are at least as many seeds as threads, otherwise one at a time
// with the threads inside each fit. Either way each seed's score is the bits fit_and_score gives.
MultiSeedResult score_seeds(const TransitionSet& data, const EstimatorConfig& config, int seeds,
                            std::uint64_t first_seed, int threads,
                            const std::atomic<bool>* cancel = nullptr);

// score_seeds on a background thread. cancel() stops it at the next training step and returns
// once the thread has ended (within a few milliseconds); the destructor cancels.
class BackgroundScore {
 public:
  BackgroundScore(TransitionSet data, EstimatorConfig config, int seeds, std::uint64_t first_seed,
                  int threads);
  ~BackgroundScore();
  BackgroundScore(const BackgroundScore&) = delete;
  BackgroundScore& operator=(const BackgroundScore&) = delete;

  bool ready() const;     // the result (or an exception) is available
  MultiSeedResult get();  // waits; rethrows what the scoring threw; call once
  void cancel();

 private:
  std::atomic<bool> cancel_{false};
  std::future<MultiSeedResult> result_;
  std::thread thread_;
};

}  // namespace mimi
