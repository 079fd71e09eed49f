#include "engine/session_summary.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "engine/stats.h"
#include "engine/study_config.h"

namespace mimi {

namespace {
std::vector<double> to_std(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}
}  // namespace

SessionSummary summarize(const Recorder& recorder) {
  const SessionRecord s = recorder.session();
  SessionSummary out;
  out.task = s.task;
  out.user = s.source.is_object() && s.source.contains("profile")
                 ? s.source["profile"].get<std::string>()
                 : s.source.dump();
  out.order = s.phase_order;
  out.finished = s.status == "finished";
  std::vector<double> mis, trues, a_rewards, b_rewards, a_mi, b_mi, waits, even, odd;
  double best_mi = -INFINITY;
  const int per_block =
      parse_study_config(s.config, recorder.path() + " (session config)").episodes_per_block;
  for (const BlockRecord& b : recorder.blocks()) {
    const auto episodes = recorder.episodes(b.id, false);
    out.episodes += static_cast<int>(episodes.size());
    // A block counts once all its episodes are in, scored or not (a session killed while the
    // worker scored its last block still has that block's rewards).
    const bool complete = b.true_reward || static_cast<int>(episodes.size()) >= per_block;
    if (b.phase == "practice" || !complete) continue;
    ++out.blocks;
    if (b.true_reward) waits.push_back(b.wait_seconds);
    auto& rewards = b.phase == "A" ? a_rewards : b_rewards;
    std::vector<double> block_rewards;
    for (const EpisodeRecord& e : episodes) block_rewards.push_back(e.true_reward);
    rewards.insert(rewards.end(), block_rewards.begin(), block_rewards.end());
    if (b.phase == "B") out.final_params = to_std(b.params);
    if (!b.mi) continue;  // a block too short to score: its rewards count, it has no MI
    // The reward's own split-half rho is over the blocks that spearman_mi_true ranks.
    if (const auto halves = even_odd_means(block_rewards)) {
      even.push_back(halves->first);
      odd.push_back(halves->second);
    }
    mis.push_back(*b.mi);
    trues.push_back(*b.true_reward);
    (b.phase == "A" ? a_mi : b_mi).push_back(*b.mi);
    if (b.phase == "B" && *b.mi > best_mi) {
      best_mi = *b.mi;
      out.best_params = to_std(b.params);
    }
  }
  out.a_true_reward = mean(a_rewards);
  out.a_mi = mean(a_mi);
  out.b_true_reward = mean(b_rewards);
  out.b_mi = mean(b_mi);
  const std::size_t last = std::min<std::size_t>(50, b_rewards.size());
  out.b_last50_true_reward =
      mean(std::vector<double>(b_rewards.end() - static_cast<long>(last), b_rewards.end()));
  out.spearman_mi_true = spearman(mis, trues);
  out.reward_split_half = spearman(even, odd);
  out.wait_p95_seconds = percentile(waits, 0.95);
  return out;
}

nlohmann::json to_json(const SessionSummary& s) {
  // JSON has no NaN: an undefined figure (an empty phase, too few blocks) is null.
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  return {{"task", s.task},
          {"user", s.user},
          {"order", s.order},
          {"blocks", s.blocks},
          {"episodes", s.episodes},
          {"finished", s.finished},
          {"final_params", s.final_params},
          {"best_params", s.best_params},
          {"phases",
           {{"A", {{"true_reward", number(s.a_true_reward)}, {"mi", number(s.a_mi)}}},
            {"B",
             {{"true_reward", number(s.b_true_reward)},
              {"mi", number(s.b_mi)},
              {"last50_true_reward", number(s.b_last50_true_reward)}}}}},
          {"spearman_mi_true", number(s.spearman_mi_true)},
          {"reward_split_half", number(s.reward_split_half)},
          {"wait_p95_seconds", number(s.wait_p95_seconds)}};
}

}  // namespace mimi
