// mimi eval: does the MI score rank interfaces the way the ground truth does (paper section 5.1,
// Q1)? Every block of phases A and B of the recordings (or every block of a CSV dataset) scored
// again with K estimator seeds, beside its true reward; Spearman's rho per file and pooled; means
// per condition; and, on request, rho as a function of the time offset (the paper's Figure 3d).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "app/cli_util.h"
#include "app/commands.h"
#include "engine/offline_eval.h"
#include "engine/recorder.h"
#include "estimator/episode_csv.h"
#include "estimator/multi_seed.h"

namespace mimi {

namespace {
struct EvalOptions {
  std::vector<std::string> recordings;
  std::string csv;
  CsvEvalColumns columns;
  std::string x_columns, s_columns;
  std::string only_conditions;  // --csv: the conditions to score (empty: all)
  bool seed_given = false;
  std::string delta = "1";
  std::string delta_sweep;
  int seeds = 10;  // DESIGN.md: offline, a score is averaged over 10 estimator seeds
  int steps = EstimatorConfig{}.steps;
  int threads = 0;  // 0: all cores
  bool json = false;
};

// Every delta scored: the main one first, then the sweep's (each once).
struct Deltas {
  Delta main;
  std::vector<Delta> sweep;
};

Delta parse_delta_flag(const std::string& text, const std::string& flag) {
  try {
    return parse_delta(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(flag + ": " + e.what());
  }
}

Deltas parse_deltas(const EvalOptions& o) {
  Deltas d{parse_delta_flag(o.delta, "--delta"), {}};
  if (o.delta_sweep.empty()) return d;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = o.delta_sweep.find(',', begin);
    std::string item = o.delta_sweep.substr(begin, comma - begin);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (item.empty()) throw UsageError("--delta-sweep: empty item in '" + o.delta_sweep + "'");
    const Delta delta = parse_delta_flag(item, "--delta-sweep");
    for (const Delta& earlier : d.sweep)
      if (to_string(earlier) == to_string(delta))
        throw UsageError("--delta-sweep: " + item + " is named twice");
    d.sweep.push_back(delta);
    if (comma == std::string::npos) return d;
    begin = comma + 1;
  }
}

// The flags that describe a CSV dataset and their values: the required ones, and --block.
std::vector<std::pair<std::string, std::string>> csv_flags(const EvalOptions& o,
                                                           bool with_optional) {
  std::vector<std::pair<std::string, std::string>> flags = {
      {"--x", o.x_columns},
      {"--s", o.s_columns},
      {"--condition", o.columns.condition},
      {"--true-reward", o.columns.true_reward}};
  if (with_optional) {
    flags.emplace_back("--block", o.columns.block);
    flags.emplace_back("--conditions", o.only_conditions);
  }
  return flags;
}

void check_mode(const EvalOptions& o) {
  if (o.csv.empty()) {
    if (o.recordings.empty())
      throw UsageError("name the recordings to evaluate (FILE.sqlite...) or a dataset with --csv");
    for (const auto& [flag, value] : csv_flags(o, true))
      if (!value.empty()) throw UsageError(flag + " applies to --csv only");
    if (o.seed_given)
      throw UsageError(
          "--seed applies to --csv only (a recording's seeds derive from its session seed)");
    // The same file under two names (./a.sqlite, a link) would be counted twice, and its blocks
    // would predict themselves in interface_rho.
    std::map<std::string, std::string> seen;  // the file itself -> the name it was given as
    for (const std::string& f : o.recordings) {
      std::error_code ec;
      const std::filesystem::path file = std::filesystem::weakly_canonical(f, ec);
      const auto [at, added] = seen.emplace(ec ? f : file.string(), f);
      if (!added)
        throw UsageError(at->second == f ? f + " is named twice"
                                         : f + " and " + at->second + " are the same recording");
    }
    return;
  }
  if (!o.recordings.empty())
    throw UsageError("give either recordings or --csv, not both (" + o.recordings[0] + ")");
  for (const auto& [flag, value] : csv_flags(o, false))
    if (value.empty()) throw UsageError("--csv needs " + flag);
}

// The blocks of the conditions --conditions names (in the dataset's order); each must be there.
std::vector<EvalBlock> keep_conditions(std::vector<EvalBlock> blocks, const EvalOptions& o) {
  std::set<std::string> present;
  for (const EvalBlock& b : blocks) present.insert(b.condition);
  const std::vector<std::string> wanted = split_column_list(o.only_conditions, "--conditions");
  for (const std::string& c : wanted)
    if (!present.count(c)) {
      std::string all;
      for (const std::string& p : present) all += (all.empty() ? "" : ", ") + p;
      throw UsageError("--conditions: " + o.csv + " has no condition '" + c + "' (it has " + all +
                       ")");
    }
  std::vector<EvalBlock> kept;
  for (EvalBlock& b : blocks)
    if (std::find(wanted.begin(), wanted.end(), b.condition) != wanted.end())
      kept.push_back(std::move(b));
  return kept;
}

std::vector<EvalBlock> load_blocks(const EvalOptions& o) {
  if (o.csv.empty()) {
    std::vector<EvalBlock> all;
    std::string first_task;
    for (const std::string& path : o.recordings) {
      // The cursor's distance and the lander's success do not rank on one scale. Asked of the
      // session, not of the blocks: a recording with no complete block still names its task.
      const std::string task = Recorder::open_to_read(path).session().task;
      if (first_task.empty()) first_task = task;
      if (task != first_task)
        throw UsageError(path + " is a " + task + " recording, " + o.recordings[0] + " a " +
                         first_task + " one: evaluate one task at a time");
      for (EvalBlock& b : recording_blocks(path)) all.push_back(std::move(b));
    }
    return all;
  }
  CsvEvalColumns columns = o.columns;
  columns.x = split_column_list(o.x_columns, "--x");
  columns.s = split_column_list(o.s_columns, "--s");
  std::vector<EvalBlock> blocks = csv_blocks(o.csv, columns);
  if (!o.only_conditions.empty()) blocks = keep_conditions(std::move(blocks), o);
  return blocks;
}

// A recording's block as the logs name it, "3 (A 1)" (its phase's blocks counted from 1); a CSV
// dataset's by its label.
std::string block_label(const EvalBlock& b) {
  return b.block_id ? b.label + " (" + b.phase + " " + std::to_string(b.phase_index + 1) + ")"
                    : b.label;
}

std::string block_name(const EvalBlock& b) {
  return b.block_id ? "block " + block_label(b) : "block '" + b.label + "'";
}

// Data too small for the estimator in every block is bad input, not a table of nulls; told
// before anything is logged, so that it is the one line on stderr.
void check_enough_data(const std::vector<EvalBlock>& blocks, Delta delta,
                       const EstimatorConfig& config) {
  std::string first_reason;
  for (const EvalBlock& b : blocks) {
    const std::string reason = too_little_data(b, delta, config);
    if (reason.empty()) return;
    if (first_reason.empty()) first_reason = b.file + " " + block_name(b) + ": " + reason;
  }
  throw UsageError("no block has the data to be scored at delta " + to_string(delta) + " (" +
                   first_reason + ")");
}

std::vector<BlockScore> score_all(const std::vector<EvalBlock>& blocks, Delta delta,
                                  const EstimatorConfig& config, int seeds, int threads) {
  std::vector<BlockScore> scores;
  for (const EvalBlock& b : blocks) {
    scores.push_back(score_eval_block(b, delta, config, seeds, threads));
    const BlockScore& s = scores.back();
    if (s.mi)
      spdlog::info("{} {}, delta {}: mi {:.3f} +- {:.3f} over {} transitions, true reward {:.4f}",
                   b.file, block_name(b), to_string(delta), *s.mi, s.mi_std, s.transitions,
                   b.true_reward);
    else
      spdlog::warn("{} {}, delta {}: not scored: {}", b.file, block_name(b), to_string(delta),
                   s.error);
    if (s.mi && s.diverged > 0)
      spdlog::warn("{} {}: {} of {} estimator seeds diverged (left out of the mean)", b.file,
                   block_name(b), s.diverged, seeds);
  }
  return scores;
}

struct SweepRow {
  Delta delta;
  RankCorrelation rho;
  int scored = 0;  // blocks with a score at this delta
};

// What mimi eval found.
struct Evaluation {
  Delta delta;                     // the main one
  std::vector<BlockScore> scores;  // at the main delta, one per block
  RankCorrelation rho;
  std::optional<InterfaceReference> interface_rho;  // recordings of one task
  RankCorrelation reward_split_half;
  std::vector<ConditionSummary> conditions;
  std::vector<SweepRow> sweep;
};

Evaluation evaluate(const std::vector<EvalBlock>& blocks, const Deltas& deltas,
                    const EstimatorConfig& config, int seeds, int threads) {
  // Each delta is scored once, whether it is the main one, in the sweep, or both.
  std::map<std::string, std::vector<BlockScore>> by_delta;
  const auto scores_at = [&](Delta d) -> const std::vector<BlockScore>& {
    auto it = by_delta.find(to_string(d));
    if (it == by_delta.end())
      it = by_delta.emplace(to_string(d), score_all(blocks, d, config, seeds, threads)).first;
    return it->second;
  };
  Evaluation e;
  e.delta = deltas.main;
  e.scores = scores_at(deltas.main);
  e.rho = rank_correlation(blocks, e.scores);
  e.interface_rho = interface_reference(blocks);
  e.reward_split_half = reward_split_half(blocks);
  // Each block is predicted from the other files' blocks alone: with few files the regression
  // has too little to go on (two sessions gave -0.29 where ten gave 0.56).
  if (e.interface_rho && e.interface_rho->rho.per_file.size() < 5)
    spdlog::warn("interface_rho rests on {} files; with fewer than 5 sessions it is mostly noise",
                 e.interface_rho->rho.per_file.size());
  e.conditions = summarize_conditions(blocks, e.scores);
  for (const Delta d : deltas.sweep) {
    const std::vector<BlockScore>& scores = scores_at(d);
    const int scored = static_cast<int>(
        std::count_if(scores.begin(), scores.end(), [](const BlockScore& s) { return s.mi; }));
    e.sweep.push_back({d, rank_correlation(blocks, scores), scored});
  }
  return e;
}

nlohmann::json block_json(const EvalBlock& b, const BlockScore& s) {
  nlohmann::json j = {{"file", b.file}};
  if (b.block_id) {
    j["block"] = *b.block_id;
    j["phase"] = b.phase;
    j["phase_index"] = b.phase_index;
  } else {
    j["block"] = b.label;
    j["phase"] = b.condition;
  }
  j["condition"] = b.condition;
  j["episodes"] = b.episodes.size();
  j["transitions"] = s.transitions;
  j["mi"] = s.mi ? number(*s.mi) : nlohmann::json();
  j["mi_std"] = s.mi ? number(s.mi_std) : nlohmann::json();
  j["diverged"] = s.diverged;
  j["true_reward"] = number(b.true_reward);
  if (!s.error.empty()) j["error"] = s.error;
  return j;
}

nlohmann::json spearman_json(const RankCorrelation& r) {
  const auto by_name = [](const std::vector<std::pair<std::string, double>>& rows) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [name, rho] : rows) out[name] = number(rho);
    return out;
  };
  return {{"pooled", number(r.pooled)},
          {"per_condition", by_name(r.per_condition)},
          {"per_file", by_name(r.per_file)}};
}

nlohmann::json conditions_json(const std::vector<ConditionSummary>& conditions) {
  nlohmann::json out = nlohmann::json::object();
  for (const ConditionSummary& c : conditions)
    out[c.condition] = {{"blocks", c.blocks},
                        {"scored", c.scored},
                        {"mi", number(c.mi)},
                        {"mi_se", number(c.mi_se)},
                        {"true_reward", number(c.true_reward)},
                        {"true_reward_se", number(c.true_reward_se)}};
  return out;
}

// Plain output: aligned columns, one table after another.
// "m +- se", "m" without an error, "-" without a mean.
std::string mean_se(double m, double se, int digits) {
  if (!std::isfinite(m)) return "-";
  return std::isfinite(se) ? fixed(m, digits) + " +- " + fixed(se, digits) : fixed(m, digits);
}

void print_table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width;
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (width.size() <= c) width.push_back(0);
      width[c] = std::max(width[c], row[c].size());
    }
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c)
      line += row[c] + std::string(c + 1 < row.size() ? width[c] - row[c].size() + 2 : 0, ' ');
    std::cout << line << "\n";
  }
}

// Pooled, then one row per condition (files pooled), then one per file.
void print_rho(const RankCorrelation& rho) {
  std::vector<std::vector<std::string>> rows = {{"pooled", fixed(rho.pooled, 3)}};
  for (const auto& [condition, r] : rho.per_condition)
    rows.push_back({"condition " + condition, fixed(r, 3)});
  for (const auto& [file, r] : rho.per_file) rows.push_back({file, fixed(r, 3)});
  print_table(rows);
}

void print_plain(const std::vector<EvalBlock>& blocks, const Evaluation& e) {
  std::vector<std::vector<std::string>> rows = {
      {"file", "block", "condition", "episodes", "mi", "mi_std", "true_reward"}};
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const EvalBlock& b = blocks[i];
    const BlockScore& s = e.scores[i];
    rows.push_back({b.file, block_label(b), b.condition, std::to_string(b.episodes.size()),
                    s.mi ? fixed(*s.mi, 3) : "-", s.mi ? fixed(s.mi_std, 3) : "-",
                    fixed(b.true_reward, 4)});
  }
  print_table(rows);
  std::cout << "\nspearman rho (mi vs true reward)\n";
  print_rho(e.rho);
  if (e.interface_rho) {
    std::cout << "\nspearman rho of the reward each interface predicts (the other blocks' kernel "
                 "regression, bandwidth "
              << e.interface_rho->bandwidth << "): what no score of the interface can beat much\n";
    print_rho(e.interface_rho->rho);
  }
  std::cout << "\nspearman rho between a block's true reward on its even and its odd episodes "
               "(r): a whole block's reward is about 2r/(1+r) reliable, and no score ranks blocks "
               "by reward much better than the square root of that\n";
  print_rho(e.reward_split_half);
  std::cout << "\nconditions (mean +- standard error over blocks)\n";
  rows = {{"condition", "blocks", "mi", "true_reward"}};
  for (const ConditionSummary& c : e.conditions)
    rows.push_back({c.condition, std::to_string(c.blocks), mean_se(c.mi, c.mi_se, 3),
                    mean_se(c.true_reward, c.true_reward_se, 4)});
  print_table(rows);
  if (e.sweep.empty()) return;
  std::cout << "\nspearman rho by time offset (delta)\n";
  rows = {{"delta", "scored", "pooled"}};
  for (const auto& [file, r] : e.sweep.front().rho.per_file) rows[0].push_back(file);
  for (const SweepRow& row : e.sweep) {
    rows.push_back({to_string(row.delta), std::to_string(row.scored), fixed(row.rho.pooled, 3)});
    for (const auto& [file, r] : row.rho.per_file) rows.back().push_back(fixed(r, 3));
  }
  print_table(rows);
}

nlohmann::json report_json(const EvalOptions& o, const std::vector<EvalBlock>& blocks,
                           const Evaluation& e, double seconds) {
  nlohmann::json report = {{"delta", to_string(e.delta)}, {"seeds", o.seeds}, {"steps", o.steps}};
  report["blocks"] = nlohmann::json::array();
  for (std::size_t i = 0; i < blocks.size(); ++i)
    report["blocks"].push_back(block_json(blocks[i], e.scores[i]));
  report["spearman"] = spearman_json(e.rho);
  if (e.interface_rho) {
    report["interface_rho"] = spearman_json(e.interface_rho->rho);
    report["interface_rho"]["bandwidth"] = e.interface_rho->bandwidth;
  }
  report["reward_split_half"] = spearman_json(e.reward_split_half);
  report["conditions"] = conditions_json(e.conditions);
  if (!e.sweep.empty()) {
    report["delta_sweep"] = nlohmann::json::array();
    for (const SweepRow& row : e.sweep) {
      nlohmann::json j = spearman_json(row.rho);
      j["delta"] = to_string(row.delta);
      j["scored"] = row.scored;
      report["delta_sweep"].push_back(j);
    }
  }
  report["seconds"] = seconds;
  return report;
}

int run_eval(const EvalOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  check_mode(o);
  const Deltas deltas = parse_deltas(o);
  const std::vector<EvalBlock> blocks = load_blocks(o);
  EstimatorConfig config;
  config.steps = o.steps;
  check_enough_data(blocks, deltas.main, config);
  const int threads = resolve_threads(o.threads);
  spdlog::info("{} blocks from {} file(s): {} seeds of {} steps each on {} threads", blocks.size(),
               o.csv.empty() ? o.recordings.size() : 1, o.seeds, o.steps, threads);

  const Evaluation e = evaluate(blocks, deltas, config, o.seeds, threads);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("evaluated {} blocks in {:.1f} s", blocks.size(), seconds);
  if (o.json)
    print_report(report_json(o, blocks, e, seconds), true);
  else
    print_plain(blocks, e);
  return 0;
}
}  // namespace

Subcommand add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Score every block of recordings (or of a CSV dataset) again with K estimator seeds and rank "
      "it against its ground-truth reward: Spearman's rho, per-condition means");
  sub->add_option("recordings", o->recordings, "Recordings (.sqlite) to evaluate");
  sub->add_option("--csv", o->csv,
                  "Instead of recordings, a per-step CSV dataset (one row per step, an episode's "
                  "last row holding its final state), with --x, --s, --condition, --true-reward");
  sub->add_option("--x", o->x_columns, "--csv: command columns, comma-separated");
  sub->add_option("--s", o->s_columns, "--csv: state columns, comma-separated");
  sub->add_option("--episode", o->columns.episode, "--csv: episode column (default: episode)");
  sub->add_option("--condition", o->columns.condition,
                  "--csv: the column naming each episode's condition (interface)");
  sub->add_option("--true-reward", o->columns.true_reward,
                  "--csv: the column holding each episode's ground-truth reward");
  sub->add_option("--block", o->columns.block,
                  "--csv: the column naming each episode's block within its condition (default: "
                  "one block per condition)");
  sub->add_option("--conditions", o->only_conditions,
                  "--csv: score only these conditions, comma-separated (default: all)");
  sub->add_option(
         "--seed", o->columns.seed,
         "--csv: base of the estimator seeds (default 0; a recording's is its session seed)")
      ->check(kUnsigned64)
      ->each([o](const std::string&) { o->seed_given = true; });
  sub->add_option("--delta", o->delta, "Time offset: a positive integer or 'end' (default 1)");
  sub->add_option("--delta-sweep", o->delta_sweep,
                  "Also rho at each of these offsets, e.g. 1,2,5,10,20,50,end");
  sub->add_option("--seeds", o->seeds, "Estimator seeds averaged per block (default 10)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--steps", o->steps, "Adam steps per fit (default 1000)")
      ->check(CLI::Range(1, 100000000));
  sub->add_option("--threads", o->threads,
                  "Threads (default 0: all cores; never more than the cores)")
      ->check(CLI::Range(0, 1024));
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {sub, [o] { return run_eval(*o); }};
}

}  // namespace mimi
