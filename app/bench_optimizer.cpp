// mimi bench optimizer: proposal latency of the Bayesian optimizer, and its simple regret against
// random search on the test problems (all maximised).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "app/commands.h"
#include "optimizer/benchmark_problems.h"

namespace mimi {

namespace {

nlohmann::json regret_figures(const BenchmarkProblem& p, int seeds) {
  double bo = 0, rs = 0;
  for (int s = 0; s < seeds; ++s) {
    bo += simple_regret(p, true, s, 30) / seeds;
    rs += simple_regret(p, false, s, 30) / seeds;
  }
  return {{"bo", bo}, {"random", rs}, {"seeds", seeds}, {"evaluations", 30}};
}

// Median wall time of ask() after n observations: hyperparameter fit (warm-started from the fit
// one observation earlier, as in a run) plus acquisition maximisation.
double propose_ms(const BenchmarkProblem& p, int n, int reps) {
  std::vector<double> ms;
  for (int r = 0; r < reps; ++r) {
    BayesOptions opt;
    opt.seed = 100 + r;
    opt.n_initial = std::min(n, 5);
    BayesOptimizer bo(p.space, opt);
    std::mt19937_64 rng(r);
    for (int k = 0; k < n; ++k) {
      if (k == n - 1) bo.ask();  // warm start, as the previous proposal of a run would leave it
      Eigen::VectorXd u(p.space.size());
      for (int i = 0; i < u.size(); ++i) u[i] = uniform01(rng);
      const Eigen::VectorXd x = p.space.from_unit(u);
      bo.tell(x, p.value(x));
    }
    const auto t0 = std::chrono::steady_clock::now();
    bo.ask();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

nlohmann::json bench_optimizer() {
  const BenchmarkProblem one = angle_problem(), eight = eight_d_problem();
  nlohmann::json latency;
  for (int n : {5, 10, 30}) {
    latency["1d"][std::to_string(n)] = propose_ms(one, n, 15);
    latency["8d"][std::to_string(n)] = propose_ms(eight, n, 15);
  }
  spdlog::info("bench optimizer: proposal latency measured, now regret over seeds");
  const double ms_1d = latency["1d"]["30"].get<double>(), ms_8d = latency["8d"]["30"].get<double>();
  return {
      {"propose_ms", latency},
      {"speedup_vs_skopt_at_30",
       {{"1d", 220.0 / ms_1d},
        {"8d", 400.0 / ms_8d},
        {"skopt_ms", {{"1d", 220.0}, {"8d", 400.0}}}}},
      {"simple_regret_30",
       {{"angle_1d", regret_figures(one, 40)},
        {"branin", regret_figures(branin_problem(), 10)},
        {"8d", regret_figures(eight, 10)},
        {"skopt_angle_1d", {{"bo", 0.008}, {"random", 0.058}}}}},
  };
}

}  // namespace mimi
