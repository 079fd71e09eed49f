// `mimi replay FILE --export-video OUT.mp4`: recorded episodes rendered without a display, with
// the scene rasteriser and OpenCV's VideoWriter, at the task's step rate; a webcam session's kept
// camera frames beside the task.
#pragma once

#include <string>
#include <vector>

#include "app/episode_replay.h"

namespace mimi {

struct VideoReport {
  int episodes = 0, frames = 0;
  int camera_frames = 0;  // frames that show a webcam session's kept camera frame
  double fps = 0;
};

// Writes the episodes numbered in `numbers` to out (an .mp4), beside it first and renamed once
// complete. Throws UsageError when the file cannot be written.
VideoReport export_replay_video(const std::string& recording, const ReplayIndex& index,
                                const std::vector<int>& numbers, const std::string& out, int width,
                                int height);

// The text shown over a replayed frame: which episode, block and interface, and the step.
std::string replay_caption(const ReplayItem& item, int frame, int frames);
std::string vector_text(const Eigen::VectorXd& v);

}  // namespace mimi
