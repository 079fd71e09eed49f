#include "estimator/fork_join.h"

#include <algorithm>

namespace mimi {

namespace {
// Spin this many polls before sleeping: a training step is ~0.3 ms, so waking by futex every step
// would cost a few percent, while spinning forever would steal a shared core.
constexpr int kSpinPolls = 20000;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Waits until done(value of a) holds: spins first, then sleeps on the atomic's futex.
template <typename Pred>
void wait_until(const std::atomic<int>& a, Pred done) {
  for (int i = 0; i < kSpinPolls; ++i) {
    if (done(a.load(std::memory_order_acquire))) return;
    cpu_relax();
  }
  for (;;) {
    const int v = a.load(std::memory_order_acquire);
    if (done(v)) return;
    a.wait(v, std::memory_order_acquire);
  }
}
}  // namespace

ForkJoin::ForkJoin(int threads) {
  for (int i = 1; i < std::max(1, threads); ++i)
    workers_.emplace_back([this, i] { worker_loop(i); });
}

ForkJoin::~ForkJoin() {
  stop_.store(true);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& t : workers_) t.join();
}

void ForkJoin::run_impl(int tasks, void* fn, Call call) {
  const int n = threads();
  if (n == 1 || tasks <= 1) {
    for (int i = 0; i < tasks; ++i) call(fn, i);
    return;
  }
  fn_ = fn;
  call_ = call;
  tasks_ = tasks;
  pending_.store(n - 1, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (int i = 0; i < tasks; i += n) call(fn, i);
  wait_until(pending_, [](int left) { return left == 0; });
}

void ForkJoin::worker_loop(int index) {
  // The generation at construction, not the one this thread first reads: run() may hand out
  // its first call before the thread gets to run, and that call must not be missed.
  int seen = 0;
  for (;;) {
    wait_until(generation_, [&](int g) { return g != seen; });
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load()) return;
    for (int i = index; i < tasks_; i += threads()) call_(fn_, i);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace mimi
