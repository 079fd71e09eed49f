// RemovedOnSignal: a file being written is removed when a signal ends the process, and only then.
#include "app/removed_on_signal.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "support/run_mimi.h"

namespace mimi {
namespace {

// Runs body in a child process; its wait status.
template <class Body>
int in_child(Body body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(RemovedOnSignal, ASignalThatEndsTheProcessRemovesTheFileAndStillEndsIt) {
  const auto dir = testing::scratch_dir("removed_on_signal_ends");
  const std::string path = (dir / "v.partial-1.mp4").string(), kept = (dir / "kept").string();
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
    std::ofstream(path) << "half";
    std::ofstream(kept) << "other";
    const int status = in_child([&] {
      const RemovedOnSignal removed(path);
      ::raise(signal);
    });
    ASSERT_TRUE(WIFSIGNALED(status)) << signal;
    EXPECT_EQ(WTERMSIG(status), signal);
    EXPECT_FALSE(std::filesystem::exists(path)) << signal;
    EXPECT_TRUE(std::filesystem::exists(kept)) << signal;
  }
}

TEST(RemovedOnSignal, AFileNoLongerWatchedOrASignalIgnoredLeavesTheFile) {
  const auto dir = testing::scratch_dir("removed_on_signal_kept");
  const std::string path = (dir / "v.mp4").string();
  std::ofstream(path) << "done";
  // Watched and then finished (renamed, say): a later Ctrl-C must not take the finished file.
  int status = in_child([&] {
    { const RemovedOnSignal removed(path); }
    ::raise(SIGTERM);
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(std::filesystem::exists(path));
  // Under nohup the hang-up is ignored: the export goes on, so its file stays.
  status = in_child([&] {
    ::signal(SIGHUP, SIG_IGN);
    const RemovedOnSignal removed(path);
    ::raise(SIGHUP);
  });
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_TRUE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace mimi
