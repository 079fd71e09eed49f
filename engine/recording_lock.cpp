#include "engine/recording_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace mimi {

std::string lock_path_for(const std::string& recording) {
  return recording + "-lock";
}

RecordingLock::RecordingLock(const std::string& recording) {
  const std::string path = lock_path_for(recording);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::invalid_argument("recording " + recording + ": cannot open its lock file " + path +
                                " (" + std::strerror(errno) + ")");
  // A lock is per open file, so a second RecordingLock in this process is refused as well.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK)
      throw std::invalid_argument("recording " + recording +
                                  " is in use: another session is writing it");
    throw std::invalid_argument("recording " + recording + ": cannot lock " + path + " (" +
                                std::strerror(error) + ")");
  }
}

RecordingLock::~RecordingLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

RecordingLock::RecordingLock(RecordingLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

bool recording_in_use(const std::string& recording) {
  const int fd = ::open(lock_path_for(recording).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;  // never locked
  // The probe holds a shared lock for an instant: a session starting in that instant is refused
  // as in use, and can simply be started again.
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

std::string session_state(const std::string& recorded_status, const std::string& recording) {
  if (recorded_status != "running" && recorded_status != "interrupted") return recorded_status;
  return recording_in_use(recording) ? "running" : "interrupted";
}

}  // namespace mimi
