// What every session recording brings along, for the subcommands that run sessions (`mimi sim`,
// `mimi study`): the log file beside it, and the command source its description names.
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/command_source.h"

namespace mimi {

// FILE.sqlite -> FILE.log
std::string log_path_for(const std::string& recording);

// dir/p<participant>_<task>_<stamp>.sqlite, or with -2, -3... before .sqlite while that name is
// in use (recording_path_in_use: a session of the participant started within the same second, or
// the WAL or journal of a recording deleted without them).
std::string new_recording_path(const std::string& dir, int participant, const std::string& task,
                               const std::string& stamp);

// Logs to stderr and to the log file beside the recording while it lives.
class SessionLog {
 public:
  explicit SessionLog(const std::string& recording);
  ~SessionLog();
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;

 private:
  std::shared_ptr<spdlog::logger> previous_;
};

// Before a session records into dir (which may not exist yet): a warning when its disk has room
// for fewer than three recordings of a `task` session (a cursor session writes about 7 MB, a
// lander session about 20 MB) or, with camera video kept, less than 4 GB (MJPG at 640 x 480 takes
// about 1 MB a second); "" when there is room or the free space cannot be read. A full disk stops
// a session without losing what it recorded, but a lab would rather know before it starts.
std::string low_space_warning(const std::string& dir, const std::string& task, bool camera_video);
// Logs low_space_warning for the folder of a recording a session starts or resumes; called once
// its SessionLog is open, so that the warning is in the log too.
void warn_if_disk_is_nearly_full(const std::string& recording, const std::string& task,
                                 bool camera_video);

// The disk under a running session, for the experimenter's dashboard.
struct SessionDiskUse {
  double free_mb = -1;      // -1: the free space cannot be read
  double written_mb = 0;    // the recording, its WAL and its camera videos so far
  double remaining_mb = 0;  // what the rest of the session should write
  // Free space for fewer than twice what is left to write: a full disk stops the session (what
  // it recorded stays), so the experimenter should make room now.
  bool low() const { return free_mb >= 0 && free_mb < 2 * remaining_mb; }
};
// The rest of the session is estimated from the task's measured size per episode, and camera
// video from its rate so far.
SessionDiskUse session_disk_use(const std::string& recording, const std::string& task,
                                int episodes_done, int episodes_total);

// Removes a recording with its WAL, shared-memory and log files (for --force).
void remove_recording(const std::string& recording);

// Descriptions stored in the session row: {"kind": "sim", "task", "profile", "intuitive_angle",
// "seed"} for a simulated user, {"kind": "device", "device": "mouse"|"keyboard", "dim"} for a
// device the app feeds.
nlohmann::json sim_source_description(const std::string& task, const std::string& profile,
                                      double intuitive_angle, std::uint64_t seed);
nlohmann::json device_source_description(const std::string& device, int dim);
// The source a description names; throws UsageError for one it cannot make.
std::unique_ptr<CommandSource> source_from(const nlohmann::json& description);

}  // namespace mimi
