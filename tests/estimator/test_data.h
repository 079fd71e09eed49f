// Synthetic data sets with known structure for the estimator tests.
#pragma once

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "estimator/transition_dataset.h"

namespace mimi::testdata {

// x, s ~ N(0, 1) (1-d each), s' = s + alpha x + N(0, 1): I(x; (s, s')) = 0.5 log(1 + alpha^2).
inline TransitionSet gaussian_channel(long n, double alpha, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g;
  TransitionSet d{Eigen::MatrixXf(1, n), Eigen::MatrixXf(1, n), Eigen::MatrixXf(1, n)};
  for (long i = 0; i < n; ++i) {
    d.x(0, i) = g(rng);
    d.s(0, i) = g(rng);
    d.s_next(0, i) = d.s(0, i) + static_cast<float>(alpha) * d.x(0, i) + g(rng);
  }
  return d;
}
inline double gaussian_channel_mi(double alpha) {
  return 0.5 * std::log(1.0 + alpha * alpha);
}

// Cursor-like episodes: start at the centre, target on the circle of radius 0.5, unit commands
// pointing at the target in the user's belief (which ignores the interface's rotation), the
// executed direction = rotation + Gaussian angle noise of the channel, moves of 0.02 refused at
// the walls, success within 0.05, at most max_steps steps. With `unrelated`, the recorded command
// is a fresh random direction that neither the goal nor the motion depends on.
inline std::vector<EpisodeData> cursor_episodes(int episodes, double rotation, double noise,
                                                bool unrelated, std::uint64_t seed,
                                                int max_steps = 300) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 2.0 * M_PI);
  std::vector<EpisodeData> out;
  for (int e = 0; e < episodes; ++e) {
    const double goal_angle = u(rng);
    const double gx = 0.5 + 0.5 * std::cos(goal_angle), gy = 0.5 + 0.5 * std::sin(goal_angle);
    double px = 0.5, py = 0.5;
    std::vector<std::array<float, 4>> rows;  // px, py, cx, cy
    for (int t = 0; t < max_steps; ++t) {
      if (std::hypot(gx - px, gy - py) <= 0.05) break;
      const double intent = std::atan2(gy - py, gx - px);
      const double command = unrelated ? u(rng) : intent;
      const double moved = (unrelated ? intent : command) + rotation + noise * g(rng);
      rows.push_back({float(px), float(py), float(std::cos(command)), float(std::sin(command))});
      const double nx = px + 0.02 * std::cos(moved), ny = py + 0.02 * std::sin(moved);
      if (nx >= 0.0 && nx < 1.0 && ny >= 0.0 && ny < 1.0) px = nx, py = ny;
    }
    EpisodeData ep;
    ep.commands.resize(static_cast<long>(rows.size()), 2);
    ep.states.resize(static_cast<long>(rows.size()) + 1, 2);
    for (size_t t = 0; t < rows.size(); ++t) {
      ep.states.row(t) << rows[t][0], rows[t][1];
      ep.commands.row(t) << rows[t][2], rows[t][3];
    }
    ep.states.row(static_cast<long>(rows.size())) << float(px), float(py);
    out.push_back(ep);
  }
  return out;
}

}  // namespace mimi::testdata
