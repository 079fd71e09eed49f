// From recorded episodes to what the MI estimator reads: the commands, and the task's MI features
// of each step's state plus the final state. The study's worker and `mimi eval` both score blocks
// through this one conversion, so an offline score sees exactly the data the online one saw.
#pragma once

#include <vector>

#include "engine/recorder.h"
#include "engine/task.h"
#include "estimator/transition_dataset.h"

namespace mimi {

// One EpisodeData per episode with steps (episodes of length 0 carry no transition and are
// skipped). The episodes must have been read with their steps.
std::vector<EpisodeData> to_episode_data(const Task& task,
                                         const std::vector<EpisodeRecord>& episodes);

}  // namespace mimi
