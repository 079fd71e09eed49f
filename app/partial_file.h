// The file an output is written to until it is whole, beside it, then renamed over it: a half
// written video or table never has the output's name. NAME.EXT is written as
// NAME.partial-PID.EXT (or -PID-2, -PID-3 ...): a name no file had, so that a file the user keeps
// under a fixed temporary-looking name is never overwritten or removed.
#pragma once

#include <optional>
#include <string>

#include "app/removed_on_signal.h"

namespace mimi {

class PartialFile {
 public:
  // Makes the file, empty. Throws UsageError when it cannot be made (no folder, no permission).
  explicit PartialFile(const std::string& target);
  // Removes the file, unless it was renamed to the target.
  ~PartialFile();
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;

  const std::string& path() const { return path_; }
  // Renames the whole file to the target (replacing what is there).
  void rename_to_target();

 private:
  std::string target_, path_;
  std::optional<RemovedOnSignal> on_signal_;  // watched before it is made: a signal leaves none
  bool renamed_ = false;
};

}  // namespace mimi
