// The headline numbers of a recorded session: the phases' true rewards and MI, the interfaces
// phase B ended on, and how well the blocks' MI ranks their reward. `mimi sim --json` prints
// them, and `mimi sessions` lists them for each recording of a data folder.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/recorder.h"

namespace mimi {

struct SessionSummary {
  std::string task, user, order;
  int blocks = 0;    // complete blocks of phases A and B, scored or not
  int episodes = 0;  // all recorded episodes, practice included
  std::vector<double> final_params, best_params;  // the last phase-B interface; the best-MI one
  double a_true_reward = 0, a_mi = 0, b_true_reward = 0, b_mi = 0, b_last50_true_reward = 0;
  double spearman_mi_true = 0;  // over the scored blocks of A and B
  // The ceiling beside it: rho between those blocks' mean true reward over their even and over
  // their odd episodes (see reward_split_half in offline_eval.h).
  double reward_split_half = 0;
  double wait_p95_seconds = 0;  // 95th percentile of the blocks' waits beyond the pause screen
  bool finished = false;
};
SessionSummary summarize(const Recorder& recorder);
nlohmann::json to_json(const SessionSummary& summary);

}  // namespace mimi
