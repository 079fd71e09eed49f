#include "app/partial_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "app/cli_util.h"

namespace mimi {

PartialFile::PartialFile(const std::string& target) : target_(target) {
  const std::filesystem::path t(target);
  const std::string start =
      (t.parent_path() / t.stem()).string() + ".partial-" + std::to_string(::getpid());
  for (int n = 1;; ++n) {
    std::string candidate = start;
    if (n > 1) candidate.append("-").append(std::to_string(n));
    candidate.append(t.extension().string());
    std::error_code ec;
    if (std::filesystem::exists(std::filesystem::symlink_status(candidate, ec))) continue;
    on_signal_.emplace(candidate);
    const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      path_ = candidate;
      return;
    }
    const int error = errno;
    on_signal_.reset();  // not ours
    if (error != EEXIST) throw UsageError("cannot write " + target + ": " + std::strerror(error));
  }
}

PartialFile::~PartialFile() {
  std::error_code ec;
  if (!renamed_) std::filesystem::remove(path_, ec);
}

void PartialFile::rename_to_target() {
  std::filesystem::rename(path_, target_);
  renamed_ = true;
}

}  // namespace mimi
