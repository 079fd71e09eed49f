// A file a command is still writing, removed if SIGINT, SIGTERM or SIGHUP ends the process while
// it is being written: Ctrl-C in a long export leaves no half-written file behind.
#pragma once

#include <string>

namespace mimi {

class RemovedOnSignal {
 public:
  // Watches path from now until destruction. Only a signal whose action is still the default
  // (ending the process) is caught, and it still ends the process, with the same signal; an
  // ignored or already handled signal is left as it is.
  explicit RemovedOnSignal(const std::string& path);
  ~RemovedOnSignal();  // stops watching; the file itself is not touched
  RemovedOnSignal(const RemovedOnSignal&) = delete;
  RemovedOnSignal& operator=(const RemovedOnSignal&) = delete;

 private:
  int slot_ = -1;  // -1 when the path did not fit a slot and is not watched
};

}  // namespace mimi
