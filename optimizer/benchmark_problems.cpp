#include "optimizer/benchmark_problems.h"

#include <cmath>
#include <numbers>
#include <random>

namespace mimi {

BenchmarkProblem angle_problem() {
  return {ParamSpace{{{"theta", 0.0, 2 * std::numbers::pi, true}}},
          [](const Eigen::VectorXd& x) { return std::cos(x[0]) + 0.5 * std::cos(2 * x[0]); }, 1.5,
          0.1};
}

BenchmarkProblem branin_problem() {
  return {ParamSpace{{{"x1", -5.0, 10.0, false}, {"x2", 0.0, 15.0, false}}},
          [](const Eigen::VectorXd& x) {
            const double pi = std::numbers::pi, b = 5.1 / (4 * pi * pi), c = 5 / pi,
                         t = 1 / (8 * pi);
            return -(std::pow(x[1] - b * x[0] * x[0] + c * x[0] - 6, 2) +
                     10 * (1 - t) * std::cos(x[0]) + 10);
          },
          -0.397887357729738, 0.0};
}

BenchmarkProblem eight_d_problem() {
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

double simple_regret(const BenchmarkProblem& p, bool use_bo, std::uint64_t seed, int n,
                     BayesOptions options) {
  options.seed = seed;
  BayesOptimizer bo(p.space, options);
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

}  // namespace mimi
