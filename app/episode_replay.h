// Recorded episodes played back: the task re-simulated from the episode's seed with its recorded
// actions (the tasks are deterministic), one Scene per step, for the replay viewer and the video
// export. The recorded states check the re-simulation.
#pragma once

#include <string>
#include <vector>

#include "engine/recorder.h"
#include "engine/session_notes.h"
#include "envs/scene.h"

namespace mimi {

// One episode of a recording, numbered 1.. in recording order (practice first).
struct ReplayItem {
  int number = 0;
  BlockRecord block;
  EpisodeRecord episode;  // without steps until loaded
};

// Every episode of the recording at path, in order. Throws std::invalid_argument for a file
// that is not a readable recording.
struct ReplayIndex {
  SessionRecord session;
  std::string state;  // finished, aborted, running (a session holds it) or interrupted
  double step_period_ms = 75;
  std::vector<ReplayItem> items;
  std::vector<SessionNote> notes;  // the experimenter's, in the order written
};
// The number of the episode a note was written during (or, between episodes, just before): the
// one after those recorded before it, the last one for a note written after the session.
int episode_of_note(const SessionNote& note, int episodes);
ReplayIndex load_replay_index(const std::string& path);

// Frame t < length shows the state before step t with that step's command and action; the last
// frame (t = length) shows the final state.
struct ReplayFrames {
  std::vector<Scene> scenes;
  std::vector<Eigen::VectorXd> commands, actions;  // per frame (zero on the last)
  int diverged_at = -1;  // first step whose re-simulated state differs from the recorded one
};
ReplayFrames replay_episode(const std::string& task, const EpisodeRecord& episode_with_steps);

// "1,4,7-9" -> {1, 4, 7, 8, 9}; throws UsageError naming the bad piece or a number
// outside 1..count.
std::vector<int> parse_episode_list(const std::string& list, int count);

}  // namespace mimi
