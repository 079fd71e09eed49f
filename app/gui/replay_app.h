// `mimi replay FILE.sqlite`: a recorded session, episode by episode. A block and episode list, the
// task re-simulated from the recording with the command and the action drawn over it, a timeline
// scrubber, play and pause, speed 0.25x to 8x, and the block's interface and score; for a webcam
// session with kept camera frames, each step's frame with the tracked hand (CameraReplay).
#pragma once

#include <string>

namespace mimi {

struct ReplayAppOptions {
  std::string recording;
  int episode = 1;         // the episode shown first (1-based, recording order)
  bool play = false;       // start playing
  double speed = 1.0;      // 0.25 .. 8
  int frame = 0;           // the frame shown first
  std::string screenshot;  // write a PNG of the window after after_frames frames, and exit
  int after_frames = 30;
  int width = 1280, height = 800;
  int display = 0;  // SDL's numbering, from 0
};

int run_replay_app(const ReplayAppOptions& options);

}  // namespace mimi
