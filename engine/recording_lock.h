// The one writer's claim on a recording. Two sessions appending to the same file (a second
// `mimi sim --resume`, or the app's Resume while a sim still runs) would interleave their blocks,
// so a session holds this for as long as it writes. It is flock(2) on FILE.sqlite-lock, a file of
// its own: opening and closing the database file outside SQLite would drop SQLite's own locks.
// The kernel releases the lock when the process dies, SIGKILL included, so a killed session can
// always be resumed. The empty lock file stays beside the recording.
#pragma once

#include <string>

namespace mimi {

// FILE.sqlite -> FILE.sqlite-lock
std::string lock_path_for(const std::string& recording);

class RecordingLock {
 public:
  // Throws std::invalid_argument when another process (or another lock here) holds it.
  explicit RecordingLock(const std::string& recording);
  ~RecordingLock();
  RecordingLock(RecordingLock&& other) noexcept;
  RecordingLock(const RecordingLock&) = delete;
  RecordingLock& operator=(const RecordingLock&) = delete;
  RecordingLock& operator=(RecordingLock&&) = delete;

 private:
  int fd_ = -1;
};

// True when a session holds the recording now (for listing it as in use).
bool recording_in_use(const std::string& recording);

// What a recording's session status means now: a session stopped before its end (killed, or by
// an error) is still "running" in its file, and is "interrupted" unless a session holds it.
std::string session_state(const std::string& recorded_status, const std::string& recording);

}  // namespace mimi
