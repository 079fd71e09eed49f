// Offline evaluation, the paper's first question (section 5.1): does the MI score rank interfaces
// the way the ground-truth reward does? Each block (one interface) of a recording, or of a dataset
// recorded elsewhere, is scored again with K estimator seeds and set beside its true reward.
//
// Seeds. A block's estimator seeds are first_seed, first_seed + 1, ... with first_seed a hash of a
// base seed and the block's label. For a recording the base is its session seed and the label its
// block id, so the same recording (copied or renamed too) always gives the same numbers; for a CSV
// dataset the base is the caller's (mimi eval --seed) and the label the block column's value. The
// CSV export of a recording, read with its block_id column as the block and its session seed as
// the base, therefore gets the very seeds, and scores, of the recording.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "estimator/mi_estimator.h"
#include "estimator/transition_dataset.h"

namespace mimi {

// One interface's data: a block of a recording, or a block (or condition) of a CSV dataset.
struct EvalBlock {
  std::string file;             // as the user named it
  std::string label;            // recordings: the block id; CSV: the block's (or condition's) value
  std::optional<int> block_id;  // recordings only
  std::string phase;            // recordings: A or B; CSV: empty
  int phase_index = -1;         // recordings: the block's index within its phase
  std::string condition;   // recordings: "random" (phase A) or "mimi" (phase B); CSV: its value
  std::string task;        // recordings: the session's task; CSV: empty
  Eigen::VectorXd params;  // recordings: the interface's parameters; CSV: empty
  std::vector<EpisodeData> episodes;
  std::vector<double> episode_rewards;  // each episode's ground-truth reward, in order
  double true_reward = 0.0;             // their mean
  std::uint64_t first_seed = 0;
};

// The first estimator seed of the block labelled `label` in a source whose base seed is `base`.
std::uint64_t eval_first_seed(std::uint64_t base, const std::string& label);

// The blocks of phases A and B of a recording, in the order they ran; practice is left out, and
// so are blocks with fewer episodes than the protocol's (an aborted session's last one), each
// skipped block logged. Throws std::invalid_argument naming the file: missing, not a recording,
// or without a complete block of phase A or B.
std::vector<EvalBlock> recording_blocks(const std::string& path);

// What `mimi eval --csv` reads: per-step rows as `mimi score` reads them, plus per-episode labels.
struct CsvEvalColumns {
  std::vector<std::string> x, s;
  std::string episode = "episode";
  std::string condition;    // the episode's condition (interface, group)
  std::string true_reward;  // the episode's ground-truth reward (a number)
  std::string block;        // optional: the block within its condition; empty: one per condition
  std::uint64_t seed = 0;   // the base of the estimator seeds
};

// The blocks of a CSV dataset in the order they first appear: with a block column, one per
// (condition, block) pair (a participant column gives each participant's block of each
// condition), else one per condition. The seeds of a block derive from its block value alone,
// so one participant's blocks of different conditions share seeds. Throws std::invalid_argument
// naming the file, line and column at fault (see read_episode_csv) or a non-numeric true reward.
std::vector<EvalBlock> csv_blocks(const std::string& path, const CsvEvalColumns& columns);

struct BlockScore {
  std::optional<double> mi;  // nats, averaged over the seeds that did not diverge; none: unscored
  double mi_std = 0.0;       // sample standard deviation over those seeds
  int diverged = 0;
  long transitions = 0;
  std::string error;  // why there is no score (too few transitions, every seed diverged)
};

// Why the block has too little data to be scored at time offset delta; empty when it has enough.
std::string too_little_data(const EvalBlock& block, Delta delta, const EstimatorConfig& config);

// Scores one block at time offset delta with `seeds` estimator seeds on `threads` threads. Data
// too small for the estimator is reported in BlockScore::error, not thrown.
BlockScore score_eval_block(const EvalBlock& block, Delta delta, const EstimatorConfig& config,
                            int seeds, int threads);

// Spearman's rho between the blocks' MI scores and true rewards, over the scored blocks: of every
// file pooled, of each condition with the files pooled (the paper's 0.87 is the "mimi" one: the
// phase-B blocks of its 12 participants), and of each file; conditions and files in the order
// they first appear. NaN where undefined.
struct RankCorrelation {
  double pooled = 0.0;
  std::vector<std::pair<std::string, double>> per_condition;
  std::vector<std::pair<std::string, double>> per_file;
};
RankCorrelation rank_correlation(const std::vector<EvalBlock>& blocks,
                                 const std::vector<BlockScore>& scores);

// What rho could reach from the interface alone: the rank correlation between each block's true
// reward and the reward its interface predicts, as if a score knew every interface's expected
// reward. A block's prediction is a Gaussian-kernel regression on the blocks of the other files
// (other sessions, other users) in the interface space's unit cube, periodic coordinates wrapped,
// its bandwidth the grid value with the least squared error over all blocks. What of a block's
// reward its interface does not predict (the episodes' goals, the user's noise and practice) no
// score of the interface can rank. Needs recordings of one task, from at least 2 files, with at
// least 3 blocks; nullopt otherwise.
struct InterfaceReference {
  double bandwidth = 0.0;  // in unit-cube lengths
  RankCorrelation rho;
};
std::optional<InterfaceReference> interface_reference(const std::vector<EvalBlock>& blocks);

// How well the ground truth agrees with itself: Spearman's rho between each block's mean true
// reward over its even-numbered episodes (0, 2, ...) and over its odd-numbered ones, over the
// blocks with at least 2 episodes, grouped as rank_correlation groups them. By Spearman-Brown a
// whole block's reward is about as reliable as 2 r / (1 + r), and no score ranks blocks by their
// reward much better than the square root of that: the rest is noise of the reward itself (the
// goals, where an episode's last step lands, the user's slips).
RankCorrelation reward_split_half(const std::vector<EvalBlock>& blocks);

// Means and standard errors over the blocks of one condition (pooled across files); the MI over
// its scored blocks only. NaN where undefined (no scored block, fewer than 2 for an error).
struct ConditionSummary {
  std::string condition;
  int blocks = 0, scored = 0;
  double mi = 0.0, mi_se = 0.0, true_reward = 0.0, true_reward_se = 0.0;
};
// In the order the conditions first appear.
std::vector<ConditionSummary> summarize_conditions(const std::vector<EvalBlock>& blocks,
                                                   const std::vector<BlockScore>& scores);

}  // namespace mimi
