// The one writer's claim on a recording. Two sessions appending to the same file (a second
// `mimi sim --resume`, or the app's Resume while a sim still runs) would interleave their blocks,
// so a session holds this for as long as it writes. It is flock(2) on FILE.sqlite-lock, a file of
// its own: opening and closing the database file outside SQLite would drop SQLite's own locks.
// The kernel releases the lock when the process dies, SIGKILL included, so a killed session can
// always be resumed. The empty lock file stays beside the recording.
// The lock is on the lock file's path, so a session checks before each write that it still
// guards the recording (check()): a lock file deleted by hand, or a recording moved with its
// -wal, would otherwise let a second session in beside it.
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

  // Empty while the lock still guards the recording where it was; else why not: the recording
  // was moved, replaced or deleted, or its lock file was deleted and another session has taken
  // it. A lock file deleted or replaced that no other session holds is made again and locked.
  std::string check();

 private:
  std::string recording_;
  int fd_ = -1;
  // The recording's file, once it exists (a new session's is made after its lock).
  bool pinned_ = false;
  unsigned long long device_ = 0, inode_ = 0;
};

// True when a session holds the recording now (for listing it as in use).
bool recording_in_use(const std::string& recording);

// What a recording's session status means now: a session stopped before its end (killed, or by
// an error) is still "running" in its file, and is "interrupted" unless a session holds it.
std::string session_state(const std::string& recorded_status, const std::string& recording);

}  // namespace mimi
