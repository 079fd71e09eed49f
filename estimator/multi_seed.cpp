#include "estimator/multi_seed.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>

#include "estimator/fork_join.h"

namespace mimi {

int resolve_threads(int requested) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // More threads than cores only add the cost of starting and joining them (1024 threads made a
  // 0.4 s evaluation take 28 s); the scores are the same for any count.
  return requested > 0 ? std::min(requested, cores) : cores;
}

MultiSeedResult score_seeds(const TransitionSet& data, const EstimatorConfig& config, int seeds,
                            std::uint64_t first_seed, int threads,
                            const std::atomic<bool>* cancel) {
  if (seeds < 1) throw std::invalid_argument("seeds must be >= 1");
  if (threads < 1) throw std::invalid_argument("threads must be >= 1");
  check_config(config);
  const auto start = std::chrono::steady_clock::now();
  MultiSeedResult r;
  r.fits.resize(static_cast<size_t>(seeds));

  if (threads == 1 || seeds < threads) {
    // One fit at a time, each using all the threads.
    std::unique_ptr<ForkJoin> pool;
    if (threads > 1) pool = std::make_unique<ForkJoin>(threads);
    for (int k = 0; k < seeds; ++k)
      r.fits[k] = fit_and_score(data, config, first_seed + k, cancel, pool.get());
    // (a cancelled fit returns at once, so the remaining seeds cost nothing)
  } else {
    // One single-threaded fit per thread; seeds handed out by a shared counter.
    std::atomic<int> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    EstimatorConfig single = config;
    single.threads = 1;
    auto work = [&] {
      for (int k; (k = next.fetch_add(1)) < seeds && !(cancel && cancel->load());) {
        try {
          r.fits[k] = fit_and_score(data, single, first_seed + k, cancel);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          next.store(seeds);
        }
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  }

  // Seeds never started because of a cancel count as cancelled.
  for (FitResult& f : r.fits)
    if (cancel && cancel->load() && f.steps_done == 0 && f.n_train == 0)
      f.status = FitStatus::cancelled;
  std::vector<double> ok;
  for (const FitResult& f : r.fits) {
    if (f.status == FitStatus::ok) ok.push_back(f.score);
    r.diverged += f.status == FitStatus::diverged;
    r.cancelled |= f.status == FitStatus::cancelled;
  }
  r.n_train = r.fits[0].n_train;
  r.n_val = r.fits[0].n_val;
  r.mean = std::nan("");
  r.std = 0.0;
  if (!ok.empty()) {
    double sum = 0.0;
    for (double s : ok) sum += s;
    r.mean = sum / static_cast<double>(ok.size());
    if (ok.size() > 1) {
      double sq = 0.0;
      for (double s : ok) sq += (s - r.mean) * (s - r.mean);
      r.std = std::sqrt(sq / static_cast<double>(ok.size() - 1));
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

BackgroundScore::BackgroundScore(TransitionSet data, EstimatorConfig config, int seeds,
                                 std::uint64_t first_seed, int threads) {
  std::packaged_task<MultiSeedResult()> task(
      [this, data = std::move(data), config, seeds, first_seed, threads] {
        return score_seeds(data, config, seeds, first_seed, threads, &cancel_);
      });
  result_ = task.get_future();
  thread_ = std::thread(std::move(task));
}

BackgroundScore::~BackgroundScore() {
  cancel();
}

bool BackgroundScore::ready() const {
  return result_.valid() && result_.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

MultiSeedResult BackgroundScore::get() {
  if (thread_.joinable()) thread_.join();
  return result_.get();
}

void BackgroundScore::cancel() {
  cancel_.store(true);
  if (thread_.joinable()) thread_.join();
}

}  // namespace mimi
