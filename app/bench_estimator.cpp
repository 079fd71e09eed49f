// mimi bench estimator: wall time of one fit at paper settings on 3,000 transitions.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "app/commands.h"
#include "estimator/dense.h"
#include "estimator/fork_join.h"
#include "estimator/mi_estimator.h"
#include "estimator/multi_seed.h"
#include "estimator/rng.h"

namespace mimi {

namespace {
// 10 cursor-like episodes of 300 steps: unit commands, moves of 0.02 along the command turned by
// a fixed rotation, refused at the walls of [0,1)^2.
TransitionSet bench_data() {
  std::mt19937_64 rng(7);
  Eigen::Matrix2f rotation;
  rotation << std::cos(0.7f), -std::sin(0.7f), std::sin(0.7f), std::cos(0.7f);
  std::vector<EpisodeData> episodes;
  for (int e = 0; e < 10; ++e) {
    EpisodeData ep;
    ep.commands.resize(300, 2);
    ep.states.resize(301, 2);
    Eigen::Vector2f p(0.5f, 0.5f);
    for (int t = 0; t < 300; ++t) {
      const float angle = uniform_float(rng, 0.0f, 6.2831853f);
      const Eigen::Vector2f x(std::cos(angle), std::sin(angle));
      ep.states.row(t) = p.transpose();
      ep.commands.row(t) = x.transpose();
      const Eigen::Vector2f next = p + 0.02f * rotation * x;
      if ((next.array() >= 0.0f).all() && (next.array() < 1.0f).all()) p = next;
    }
    ep.states.row(300) = p.transpose();
    episodes.push_back(ep);
  }
  return build_transitions(episodes, Delta{});
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

nlohmann::json bench_estimator() {
  const TransitionSet data = bench_data();
  const EstimatorConfig config;  // the paper's settings
  const int all = resolve_threads(0);
  constexpr int kFits = 5;

  std::vector<double> single, multi;
  FitProfile profile;  // summed over the single-thread fits
  for (int i = 0; i < kFits; ++i)
    single.push_back(fit_and_score(data, config, i, nullptr, nullptr, &profile).seconds);
  ForkJoin pool(all);
  for (int i = 0; i < kFits; ++i)
    multi.push_back(fit_and_score(data, config, i, nullptr, &pool).seconds);

  const auto ms_per_fit = [&](double total) { return 1000.0 * total / kFits; };
  return {{"transitions", data.size()},
          {"steps", config.steps},
          {"threads", all},
          {"fit_seconds_1thread", median(single)},
          {"fit_seconds_all", median(multi)},
          {"isa", dense_kernels().isa},
          {"ms_per_fit_1thread",
           {{"prepare", ms_per_fit(profile.prepare)},
            {"batch", ms_per_fit(profile.batch)},
            {"critic_shards", ms_per_fit(profile.critic)},
            {"update", ms_per_fit(profile.update)},
            {"validate", ms_per_fit(profile.validate)}}}};
}

}  // namespace mimi
