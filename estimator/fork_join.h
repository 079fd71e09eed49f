// A tiny fork-join pool for the shards of one training step: run(n, fn) calls fn(0..n-1), task i
// on thread i % threads (the caller is thread 0), and returns when all are done. Workers spin
// briefly, then sleep on a futex (std::atomic::wait), so a step costs microseconds to hand out.
#pragma once

#include <atomic>
#include <thread>
#include <vector>

namespace mimi {

class ForkJoin {
 public:
  explicit ForkJoin(int threads);
  ~ForkJoin();
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  template <typename Fn>
  void run(int tasks, Fn& fn) {
    run_impl(tasks, &fn, [](void* f, int i) { (*static_cast<Fn*>(f))(i); });
  }

 private:
  using Call = void (*)(void*, int);
  void run_impl(int tasks, void* fn, Call call);
  void worker_loop(int index);

  std::vector<std::thread> workers_;
  void* fn_ = nullptr;
  Call call_ = nullptr;
  int tasks_ = 0;
  std::atomic<int> generation_{0};  // bumped once per run(); workers wait on it
  std::atomic<int> pending_{0};     // workers still busy with the current run
  std::atomic<bool> stop_{false};
};

}  // namespace mimi
