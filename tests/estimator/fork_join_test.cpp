// The shard pool: every task runs once, on every run, including the first one after construction.
#include "estimator/fork_join.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace mimi {
namespace {

// A deadlock cannot be unwound: past the limit the process exits, failing the test, instead of
// hanging the suite.
class Watchdog {
 public:
  explicit Watchdog(std::chrono::seconds limit)
      : thread_([this, limit] {
          const auto until = std::chrono::steady_clock::now() + limit;
          while (!done_ && std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
          if (!done_) {
            std::fprintf(stderr, "deadlock: the pool did not finish within the limit\n");
            std::_Exit(1);
          }
        }) {}
  ~Watchdog() {
    done_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

TEST(ForkJoin, EveryTaskRunsOnceOnEveryRun) {
  Watchdog watchdog(std::chrono::seconds(20));
  ForkJoin pool(3);
  for (int run = 0; run < 200; ++run) {
    std::atomic<int> calls[7] = {};
    auto fn = [&](int i) { calls[i].fetch_add(1); };
    pool.run(7, fn);
    for (int i = 0; i < 7; ++i) ASSERT_EQ(calls[i].load(), 1) << "run " << run << ", task " << i;
  }
}

// Regression: a worker thread that first ran after the pool's first run() had been handed out
// waited for the next one, and run() waited for it, forever (seen with `mimi eval --seeds 1`,
// which builds a pool and fits at once, on a loaded machine).
TEST(ForkJoin, ARunRightAfterConstructionReachesEveryWorker) {
  Watchdog watchdog(std::chrono::seconds(20));
  for (int k = 0; k < 300; ++k) {
    ForkJoin pool(3);
    std::atomic<int> calls{0};
    auto fn = [&](int) { calls.fetch_add(1); };
    pool.run(3, fn);
    ASSERT_EQ(calls.load(), 3) << "pool " << k;
  }
}

}  // namespace
}  // namespace mimi
