#include "engine/offline_eval.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>

#include "engine/episode_data.h"
#include "engine/interface.h"
#include "engine/recorder.h"
#include "engine/stats.h"
#include "engine/study_config.h"
#include "engine/task.h"
#include "estimator/episode_csv.h"
#include "estimator/multi_seed.h"

namespace mimi {

namespace {
// splitmix64's finaliser: neighbouring inputs give unrelated outputs.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// FNV-1a: a stable hash of text (std::hash may differ between standard libraries).
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (const unsigned char c : text) h = (h ^ c) * 0x100000001B3ull;
  return h;
}

std::optional<double> parse_finite(const std::string& text) {
  double v = 0.0;
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), last, v);
  if (ec != std::errc() || ptr != last || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string condition_of_phase(const std::string& phase) {
  return phase == "A" ? "random" : "mimi";
}
}  // namespace

std::uint64_t eval_first_seed(std::uint64_t base, const std::string& label) {
  return mix(base ^ mix(fnv1a(label)));
}

std::vector<EvalBlock> recording_blocks(const std::string& path) {
  const Recorder recorder = Recorder::open_to_read(path);
  const SessionRecord session = recorder.session();
  const StudyConfig config = parse_study_config(session.config, path + " (session config)");
  const std::unique_ptr<Task> task = make_task(session.task);
  std::vector<EvalBlock> out;
  for (const BlockRecord& b : recorder.blocks()) {
    if (b.phase != "A" && b.phase != "B") continue;  // practice is no interface under test
    const std::vector<EpisodeRecord> episodes = recorder.episodes(b.id, true);
    if (static_cast<int>(episodes.size()) < config.episodes_per_block) {
      spdlog::warn("{}: block {} ({} {}) has {} of its {} episodes: left out", path, b.id, b.phase,
                   b.phase_index + 1, episodes.size(), config.episodes_per_block);
      continue;
    }
    EvalBlock block;
    block.file = path;
    block.label = std::to_string(b.id);
    block.block_id = b.id;
    block.phase = b.phase;
    block.phase_index = b.phase_index;
    block.condition = condition_of_phase(b.phase);
    block.task = session.task;
    block.params = b.params;
    block.episodes = to_episode_data(*task, episodes);
    for (const EpisodeRecord& e : episodes) block.episode_rewards.push_back(e.true_reward);
    block.true_reward = mean(block.episode_rewards);  // as the study computed it, in its order
    block.first_seed = eval_first_seed(session.seed, block.label);
    out.push_back(std::move(block));
  }
  if (out.empty())
    throw std::invalid_argument(path + ": no complete block of phase A or B to evaluate");
  return out;
}

std::vector<EvalBlock> csv_blocks(const std::string& path, const CsvEvalColumns& columns) {
  std::vector<std::string> labels = {columns.condition, columns.true_reward};
  if (!columns.block.empty()) labels.push_back(columns.block);
  CsvEpisodes csv = read_episode_csv(path, columns.x, columns.s, columns.episode, labels);

  std::vector<EvalBlock> out;
  // A block is a (condition, block) pair: a participant column names one block per condition.
  std::map<std::pair<std::string, std::string>, std::size_t> index;  // -> position in out
  for (std::size_t i = 0; i < csv.episodes.size(); ++i) {
    const std::string& condition = csv.labels[i][0];
    const std::optional<double> reward = parse_finite(csv.labels[i][1]);
    if (!reward)
      throw std::invalid_argument(path + ", episode '" + csv.ids[i] + "', column '" +
                                  columns.true_reward + "': '" + csv.labels[i][1] +
                                  "' is not a finite number");
    const std::string& label = columns.block.empty() ? condition : csv.labels[i][2];
    const auto [it, added] = index.emplace(std::pair(condition, label), out.size());
    if (added) {
      EvalBlock block;
      block.file = path;
      block.label = label;
      block.condition = condition;
      block.first_seed = eval_first_seed(columns.seed, label);
      out.push_back(std::move(block));
    }
    out[it->second].episodes.push_back(std::move(csv.episodes[i]));
    out[it->second].episode_rewards.push_back(*reward);
  }
  for (EvalBlock& b : out) b.true_reward = mean(b.episode_rewards);
  return out;
}

namespace {
// Enough transitions for the estimator's split: what split_and_standardize demands.
std::string check_size(long transitions, Delta delta, const EstimatorConfig& config) {
  const long n_val = validation_size(transitions, config.train_fraction);
  if (n_val >= config.min_validation_samples && transitions - n_val >= 2) return "";
  // A long offset leaves short episodes (a good interface's) without transitions.
  return std::to_string(transitions) + " transitions at delta " + to_string(delta) + " leave " +
         std::to_string(n_val) + " for validation, fewer than the " +
         std::to_string(config.min_validation_samples) + " needed";
}
}  // namespace

std::string too_little_data(const EvalBlock& block, Delta delta, const EstimatorConfig& config) {
  if (block.episodes.empty()) return "no episode with a step";
  long transitions = 0;
  for (const EpisodeData& e : block.episodes) {
    const long steps = e.commands.rows();
    transitions += delta.to_end ? steps : std::max(0L, steps - delta.steps + 1);
  }
  return check_size(transitions, delta, config);
}

BlockScore score_eval_block(const EvalBlock& block, Delta delta, const EstimatorConfig& config,
                            int seeds, int threads) {
  BlockScore out;
  out.error = too_little_data(block, delta, config);
  if (block.episodes.empty()) return out;
  TransitionSet data;
  try {
    data = build_transitions(block.episodes, delta);
  } catch (const std::invalid_argument& e) {  // a command too large for the estimator's float
    out.error = std::string("its data cannot be scored: ") + e.what();
    return out;
  }
  out.transitions = data.size();
  if (!out.error.empty()) return out;
  const MultiSeedResult r = score_seeds(data, config, seeds, block.first_seed, threads);
  out.diverged = r.diverged;
  if (std::isfinite(r.mean)) {
    out.mi = r.mean;
    out.mi_std = r.std;
  } else {
    out.error = "every estimator seed diverged";
  }
  return out;
}

namespace {
// Spearman's rho between values[i] and targets[i], over the blocks with a value.
RankCorrelation rank_pairs(const std::vector<EvalBlock>& blocks,
                           const std::vector<std::optional<double>>& values,
                           const std::vector<double>& targets) {
  // Groups in the order they first appear, each with its (value, reward) pairs.
  struct Groups {
    std::vector<std::string> order;
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> pairs;
    void add(const std::string& key, const std::optional<double>& value, double reward) {
      auto [it, added] = pairs.try_emplace(key);
      if (added) order.push_back(key);
      if (!value) return;
      it->second.first.push_back(*value);
      it->second.second.push_back(reward);
    }
    std::vector<std::pair<std::string, double>> rho() const {
      std::vector<std::pair<std::string, double>> out;
      for (const std::string& key : order) {
        const auto& [v, r] = pairs.at(key);
        out.emplace_back(key, spearman(v, r));
      }
      return out;
    }
  };
  Groups all, by_condition, by_file;  // all: one group
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    all.add("", values[i], targets[i]);
    by_condition.add(blocks[i].condition, values[i], targets[i]);
    by_file.add(blocks[i].file, values[i], targets[i]);
  }
  RankCorrelation out;
  out.pooled = spearman(all.pairs[""].first, all.pairs[""].second);
  out.per_condition = by_condition.rho();
  out.per_file = by_file.rho();
  return out;
}

// Spearman's rho between values[i] and blocks[i]'s true reward, over the blocks with a value.
RankCorrelation rank_against_reward(const std::vector<EvalBlock>& blocks,
                                    const std::vector<std::optional<double>>& values) {
  std::vector<double> rewards;
  for (const EvalBlock& b : blocks) rewards.push_back(b.true_reward);
  return rank_pairs(blocks, values, rewards);
}
}  // namespace

RankCorrelation rank_correlation(const std::vector<EvalBlock>& blocks,
                                 const std::vector<BlockScore>& scores) {
  std::vector<std::optional<double>> mi;
  for (const BlockScore& s : scores) mi.push_back(s.mi);
  return rank_against_reward(blocks, mi);
}

RankCorrelation reward_split_half(const std::vector<EvalBlock>& blocks) {
  std::vector<std::optional<double>> even;
  std::vector<double> odd;
  for (const EvalBlock& b : blocks) {
    const auto halves = even_odd_means(b.episode_rewards);
    even.push_back(halves ? std::optional(halves->first) : std::nullopt);
    odd.push_back(halves ? halves->second : 0.0);
  }
  return rank_pairs(blocks, even, odd);
}

std::optional<InterfaceReference> interface_reference(const std::vector<EvalBlock>& blocks) {
  const long n = static_cast<long>(blocks.size());
  if (n < 3 || blocks.front().task.empty()) return std::nullopt;
  for (const EvalBlock& b : blocks)
    if (b.task != blocks.front().task) return std::nullopt;
  const ParamSpace space = make_task_interface(blocks.front().task)->space();
  Eigen::MatrixXd u(space.size(), n);  // one block's interface per column
  Eigen::VectorXd reward(n);
  // A block is predicted from the other files' blocks only: its own file's rewards would make the
  // prediction fall as its own reward rises (a leave-one-out mean), ranking noise against itself.
  Eigen::MatrixXd other_file(n, n);
  for (long i = 0; i < n; ++i) {
    u.col(i) = space.to_unit(blocks[i].params);
    reward[i] = blocks[i].true_reward;
    for (long j = 0; j < n; ++j) other_file(i, j) = blocks[i].file != blocks[j].file;
  }
  if (other_file.sum() == 0.0) return std::nullopt;
  // Squared distances between every pair, a periodic coordinate the shorter way round.
  Eigen::MatrixXd d2 = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < space.size(); ++k) {
    Eigen::ArrayXXd d =
        (u.row(k).transpose().replicate(1, n) - u.row(k).replicate(n, 1)).array().abs();
    if (space.dims[k].periodic) d = d.min(1.0 - d);
    d2.array() += d.square();
  }
  InterfaceReference best;
  double best_error = INFINITY;
  Eigen::VectorXd best_prediction;
  for (const double h : {0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
    const Eigen::MatrixXd w = (-0.5 * d2.array() / (h * h)).exp().matrix().cwiseProduct(other_file);
    const Eigen::VectorXd total = w.rowwise().sum();
    if ((total.array() <= 1e-300).any()) continue;  // a block with no neighbour at this width
    const Eigen::VectorXd prediction = (w * reward).cwiseQuotient(total);
    const double error = (prediction - reward).squaredNorm();
    if (error < best_error) {
      best_error = error;
      best.bandwidth = h;
      best_prediction = prediction;
    }
  }
  if (!std::isfinite(best_error)) return std::nullopt;
  best.rho = rank_against_reward(
      blocks, std::vector<std::optional<double>>(best_prediction.begin(), best_prediction.end()));
  return best;
}

std::vector<ConditionSummary> summarize_conditions(const std::vector<EvalBlock>& blocks,
                                                   const std::vector<BlockScore>& scores) {
  std::vector<std::string> order;
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> values;  // mi, reward
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    auto [it, added] = values.try_emplace(blocks[i].condition);
    if (added) order.push_back(blocks[i].condition);
    if (scores[i].mi) it->second.first.push_back(*scores[i].mi);
    it->second.second.push_back(blocks[i].true_reward);
  }
  std::vector<ConditionSummary> out;
  for (const std::string& c : order) {
    const auto& [mis, rewards] = values[c];
    out.push_back({c, static_cast<int>(rewards.size()), static_cast<int>(mis.size()), mean(mis),
                   standard_error(mis), mean(rewards), standard_error(rewards)});
  }
  return out;
}

}  // namespace mimi
