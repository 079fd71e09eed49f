#include "engine/recording_lock.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace mimi {

std::string lock_path_for(const std::string& recording) {
  return recording + "-lock";
}

namespace {
bool same_file(const struct stat& a, const struct stat& b) {
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}
}  // namespace

RecordingLock::RecordingLock(const std::string& recording) : recording_(recording) {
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

RecordingLock::RecordingLock(RecordingLock&& other) noexcept
    : recording_(std::move(other.recording_)),
      fd_(std::exchange(other.fd_, -1)),
      pinned_(other.pinned_),
      device_(other.device_),
      inode_(other.inode_) {}

std::string RecordingLock::check() {
  struct stat now {};
  if (::stat(recording_.c_str(), &now) != 0) {
    if (pinned_ || errno != ENOENT) {
      // SQLite keeps the WAL of a moved file under the old name, unmerged.
      std::string why = recording_ + " was moved or deleted while the session ran";
      if (::access((recording_ + "-wal").c_str(), F_OK) == 0)
        why += " (its last episodes are in " + recording_ + "-wal" +
               ", which belongs beside the moved file, named as it is with -wal added)";
      return why;
    }
  } else if (!pinned_) {
    pinned_ = true, device_ = now.st_dev, inode_ = now.st_ino;
  } else if (now.st_dev != device_ || now.st_ino != inode_) {
    return recording_ + " was replaced by another file while the session ran (a " + recording_ +
           "-wal and -shm beside it are this session's: move them away before the new file is "
           "opened, or they are read into it)";
  }
  const std::string path = lock_path_for(recording_);
  struct stat held {
  }, named{};
  if (::fstat(fd_, &held) == 0 && ::stat(path.c_str(), &named) == 0 && same_file(held, named))
    return "";
  // The lock file was deleted or replaced: take the one at its path now, unless another has.
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (fd >= 0) ::close(fd);
    return "the lock file " + path +
           " was deleted while the session ran, and another session holds the recording now";
  }
  ::close(std::exchange(fd_, fd));
  spdlog::warn("the lock file {} was deleted while the session ran: it is made again", path);
  return "";
}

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
