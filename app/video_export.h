// `mimi replay FILE --export-video OUT.mp4`: recorded episodes rendered without a display, with
// the scene rasteriser and OpenCV's VideoWriter, at the task's step rate; a webcam session's kept
// camera frames beside the task.
#pragma once

#include <string>
#include <vector>

#include "app/episode_replay.h"

namespace mimi {

struct DamagedEpisode {
  int number = 0;  // 1-based, recording order
  std::string why;
};

// An episode whose re-simulation left the recorded states (a state edited by hand, a recording of
// another version of the task): shown, with a warning on its frames from that step on.
struct DepartedEpisode {
  int number = 0;  // 1-based, recording order
  int step = 0;    // the first step whose recorded state the re-simulation does not reach
};

struct VideoReport {
  int episodes = 0, frames = 0;  // episodes shown, and every frame written
  int camera_frames = 0;         // frames that show a webcam session's kept camera frame
  std::vector<std::string> camera_problems;  // why the others show none (a video moved away)
  double fps = 0;
  std::vector<DamagedEpisode> damaged;  // each shown as a second that says why, in its place
  std::vector<DepartedEpisode> departed;
};

// Writes the episodes numbered in `numbers` to out (an .mp4), beside it first and renamed once
// complete; a damaged episode is a second saying why, in its place. Throws UsageError when the
// file cannot be written, or exists and `replace` is false, and then leaves none.
VideoReport export_replay_video(const std::string& recording, const ReplayIndex& index,
                                const std::vector<int>& numbers, const std::string& out, int width,
                                int height, bool replace);

// The text shown over a replayed frame: which episode and block, its MI, and the step.
std::string replay_caption(const ReplayItem& item, int frame, int frames);
// The block's interface, "params (0.12, -0.53, ...)": a line of its own, as the lander's eight
// values do not fit beside the caption.
std::string params_caption(const BlockRecord& block);
std::string vector_text(const Eigen::VectorXd& v);

}  // namespace mimi
