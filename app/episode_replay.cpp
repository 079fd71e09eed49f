#include "app/episode_replay.h"

#include <algorithm>
#include <sstream>

#include "app/cli_util.h"
#include "engine/recording_lock.h"
#include "engine/study_config.h"
#include "engine/task.h"

namespace mimi {

ReplayIndex load_replay_index(const std::string& path) {
  Recorder recorder = Recorder::open_to_read(path);
  ReplayIndex index;
  index.session = recorder.session();
  index.state = session_state(index.session.status, path);
  index.step_period_ms =
      parse_study_config(index.session.config, path + " (session config)").step_period_ms;
  int number = 0;
  for (const BlockRecord& b : recorder.blocks())
    for (EpisodeRecord& e : recorder.episodes(b.id, false))
      index.items.push_back({++number, b, std::move(e)});
  index.notes = notes_of(recorder);
  return index;
}

int episode_of_note(const SessionNote& note, int episodes) {
  const nlohmann::json done = note.where.value("episodes_done", nlohmann::json());
  const int before = done.is_number_integer() ? done.get<int>() : episodes;
  return std::clamp(before + 1, 1, std::max(1, episodes));
}

ReplayFrames replay_episode(const std::string& task_name, const EpisodeRecord& e) {
  ReplayFrames out;
  std::unique_ptr<Task> task = make_task(task_name);
  task->reset(e.seed);
  const int dx = e.steps.empty() ? 2 : static_cast<int>(e.steps[0].command.size());
  const int da = e.steps.empty() ? 2 : static_cast<int>(e.steps[0].action.size());
  for (const StepRecord& s : e.steps) {
    if (task->done()) {  // the recording has more steps than the task allows: it cannot be this
                         // task
      out.diverged_at = s.t;
      break;
    }
    if (out.diverged_at < 0 && (task->state() - s.state).norm() > 1e-9) out.diverged_at = s.t;
    out.scenes.push_back(task->scene(s.command, s.action));
    out.commands.push_back(s.command);
    out.actions.push_back(s.action);
    task->step(s.action);
  }
  out.scenes.push_back(task->scene(Eigen::VectorXd::Zero(dx), Eigen::VectorXd::Zero(da)));
  out.commands.push_back(Eigen::VectorXd::Zero(dx));
  out.actions.push_back(Eigen::VectorXd::Zero(da));
  return out;
}

std::vector<int> parse_episode_list(const std::string& list, int count) {
  std::vector<int> out;
  std::stringstream in(list);
  std::string piece;
  const auto number = [&](const std::string& text) {
    try {
      std::size_t used = 0;
      const int n = std::stoi(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
      if (n < 1 || n > count)
        throw UsageError("--episodes: " + text + " is outside 1.." + std::to_string(count));
      return n;
    } catch (const std::logic_error&) {
      throw UsageError("--episodes: '" + text + "' is not an episode number");
    }
  };
  while (std::getline(in, piece, ',')) {
    const std::size_t dash = piece.find('-');
    if (dash == std::string::npos) {
      out.push_back(number(piece));
      continue;
    }
    const int a = number(piece.substr(0, dash)), b = number(piece.substr(dash + 1));
    if (b < a) throw UsageError("--episodes: the range " + piece + " runs backwards");
    for (int n = a; n <= b; ++n) out.push_back(n);
  }
  if (out.empty()) throw UsageError("--episodes: empty list");
  std::vector<bool> listed(count + 1, false);  // an episode twice is a typo, not a wish
  for (const int n : out) {
    if (listed[n])
      throw UsageError("--episodes: episode " + std::to_string(n) + " is listed twice");
    listed[n] = true;
  }
  return out;
}

}  // namespace mimi
