// mimi score: the MI score of any per-step CSV recording (paper Alg. 1, averaged over seeds).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <thread>

#include "app/cli_util.h"
#include "app/commands.h"
#include "estimator/episode_csv.h"
#include "estimator/multi_seed.h"

namespace mimi {

namespace {
struct ScoreOptions {
  std::string input, x_columns, s_columns;
  std::string episode_column = "episode";
  std::string delta = "1";
  int steps = EstimatorConfig{}.steps;
  int seeds = 10;  // DESIGN.md: offline, a score is averaged over 10 estimator seeds
  std::uint64_t seed = 0;
  int threads = 0;  // 0: all cores
  bool json = false;
};

int run_score(const ScoreOptions& o) {
  const std::vector<std::string> xs = split_column_list(o.x_columns, "--x");
  const std::vector<std::string> ss = split_column_list(o.s_columns, "--s");
  const Delta delta = parse_delta(o.delta);
  const CsvEpisodes csv = read_episode_csv(o.input, xs, ss, o.episode_column);
  const TransitionSet data = build_transitions(csv.episodes, delta);
  EstimatorConfig config;
  config.steps = o.steps;
  const long n_val = validation_size(data.size(), config.train_fraction);
  if (n_val < config.min_validation_samples || data.size() - n_val < 2)
    throw UsageError(o.input + ": too few samples: " + std::to_string(csv.rows) + " rows in " +
                     std::to_string(csv.episodes.size()) + " episodes give " +
                     std::to_string(data.size()) + " transitions (delta " + to_string(delta) +
                     "), " + std::to_string(n_val) + " for validation; at least " +
                     std::to_string(config.min_validation_samples) + " are needed");
  const int threads = resolve_threads(o.threads);

  const MultiSeedResult r = score_seeds(data, config, o.seeds, o.seed, threads);
  if (r.diverged > 0) {
    for (size_t k = 0; k < r.fits.size(); ++k)
      if (r.fits[k].status == FitStatus::diverged) {
        std::cerr << "mimi score: error: the estimator diverged for " << r.diverged << " of "
                  << o.seeds << " seeds (first: seed " << o.seed + k << ", " << r.fits[k].message
                  << ")\n";
        break;
      }
    return 1;
  }
  spdlog::info("scored {}: {} episodes, {} transitions, {} seeds in {:.2f} s on {} threads",
               o.input, csv.episodes.size(), data.size(), o.seeds, r.seconds, threads);
  print_report({{"mi", r.mean},
                {"mi_std", r.std},
                {"seeds", o.seeds},
                {"n_train", r.n_train},
                {"n_val", r.n_val},
                {"seconds", r.seconds}},
               o.json);
  return 0;
}
}  // namespace

Subcommand add_score_command(CLI::App& app) {
  auto opts = std::make_shared<ScoreOptions>();
  CLI::App* sub = app.add_subcommand(
      "score",
      "Estimate I(x_t; (s_t, s_t+delta)) in nats from a per-step CSV (one row per step, "
      "an episode's last row holding its final state)");
  sub->add_option("--input", opts->input, "CSV file with a header")->required();
  sub->add_option("--x", opts->x_columns, "Command columns, comma-separated")->required();
  sub->add_option("--s", opts->s_columns, "State columns, comma-separated")->required();
  sub->add_option("--episode", opts->episode_column, "Episode column (default: episode)");
  sub->add_option("--delta", opts->delta, "Time offset: a positive integer or 'end' (default 1)");
  sub->add_option("--steps", opts->steps, "Adam steps per fit (default 1000)")
      ->check(CLI::Range(1, 100000000));
  sub->add_option("--seeds", opts->seeds, "Estimator seeds averaged (default 10)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--seed", opts->seed, "First estimator seed (then seed+1, ...)")
      ->check(kUnsigned64);
  sub->add_option("--threads", opts->threads,
                  "Threads (default 0: all cores; never more than the cores)")
      ->check(CLI::Range(0, 1024));
  sub->add_flag("--json", opts->json, "Print one JSON object on stdout");
  return {sub, [opts] { return run_score(*opts); }};
}

}  // namespace mimi
