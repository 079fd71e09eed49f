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
#include "optimizer/bayes_optimizer.h"

namespace mimi {

namespace {

struct Problem {
  ParamSpace space;
  std::function<double(const Eigen::VectorXd&)> value;  // noiseless
  double best_value;
  double noise_sd;
};

// The angle function: optimum 1.5 at theta = 0 == 2 pi, observed with noise sd 0.1.
Problem angle_problem() {
  return {ParamSpace{{{"theta", 0.0, 2 * std::numbers::pi, true}}},
          [](const Eigen::VectorXd& x) { return std::cos(x[0]) + 0.5 * std::cos(2 * x[0]); }, 1.5,
          0.1};
}

Problem branin_problem() {  // -Branin on [-5, 10] x [0, 15]
  return {ParamSpace{{{"x1", -5.0, 10.0, false}, {"x2", 0.0, 15.0, false}}},
          [](const Eigen::VectorXd& x) {
            const double pi = std::numbers::pi, b = 5.1 / (4 * pi * pi), c = 5 / pi,
                         t = 1 / (8 * pi);
            return -(std::pow(x[1] - b * x[0] * x[0] + c * x[0] - 6, 2) +
                     10 * (1 - t) * std::cos(x[0]) + 10);
          },
          -0.397887357729738, 0.0};
}

// A rippled bowl on [-1, 1]^8 with its top off-centre (8 plain weights, like the lander's).
Problem eight_d_problem() {
  ParamSpace space;
  for (int i = 0; i < 8; ++i) {
    std::string name = "w";  // (not "w" + to_string: GCC 12 warns falsely, -Wrestrict)
    space.dims.push_back({name += std::to_string(i), -1.0, 1.0, false});
  }
  return {space,
          [](const Eigen::VectorXd& x) {
            double f = 0;
            for (int i = 0; i < 8; ++i) {
              const double d = x[i] - 0.5 * std::sin(i + 1.0);
              f += 0.1 * std::cos(2 * std::numbers::pi * d) - d * d;
            }
            return f;
          },
          0.8, 0.0};
}

// Simple regret: the optimum minus the true value at the best *observed* point (skopt's res.x).
double simple_regret(const Problem& p, bool use_bo, std::uint64_t seed, int n) {
  BayesOptions opt;
  opt.seed = seed;
  BayesOptimizer bo(p.space, opt);
  std::mt19937_64 rng(seed + 1000), noise_rng(seed + 7777);
  std::normal_distribution<double> noise(0.0, 1.0);
  double best_y = -INFINITY, regret = 0;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd x;
    if (use_bo) {
      x = bo.ask().params;
    } else {
      Eigen::VectorXd u(p.space.size());
      for (int i = 0; i < u.size(); ++i) u[i] = uniform01(rng);
      x = p.space.from_unit(u);
    }
    const double y = p.value(x) + p.noise_sd * noise(noise_rng);
    if (use_bo) bo.tell(x, y);
    if (y > best_y) {
      best_y = y;
      regret = p.best_value - p.value(x);
    }
  }
  return regret;
}

nlohmann::json regret_figures(const Problem& p, int seeds) {
  double bo = 0, rs = 0;
  for (int s = 0; s < seeds; ++s) {
    bo += simple_regret(p, true, s, 30) / seeds;
    rs += simple_regret(p, false, s, 30) / seeds;
  }
  return {{"bo", bo}, {"random", rs}, {"seeds", seeds}, {"evaluations", 30}};
}

// Median wall time of ask() after n observations: hyperparameter fit (warm-started from the fit
// one observation earlier, as in a run) plus acquisition maximisation.
double propose_ms(const Problem& p, int n, int reps) {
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
  const Problem one = angle_problem(), eight = eight_d_problem();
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
