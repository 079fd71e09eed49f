#include "engine/episode_data.h"

namespace mimi {

std::vector<EpisodeData> to_episode_data(const Task& task,
                                         const std::vector<EpisodeRecord>& episodes) {
  std::vector<EpisodeData> data;
  for (const EpisodeRecord& e : episodes) {
    if (e.steps.empty()) continue;
    const int n = static_cast<int>(e.steps.size());
    const int dx = static_cast<int>(e.steps[0].command.size());
    const int ds = static_cast<int>(task.mi_features(e.final_state).size());
    EpisodeData d{Eigen::MatrixXf(n, dx), Eigen::MatrixXf(n + 1, ds)};
    for (int t = 0; t < n; ++t) {
      d.commands.row(t) = e.steps[t].command.cast<float>().transpose();
      d.states.row(t) = task.mi_features(e.steps[t].state).cast<float>().transpose();
    }
    d.states.row(n) = task.mi_features(e.final_state).cast<float>().transpose();
    data.push_back(std::move(d));
  }
  return data;
}

}  // namespace mimi
