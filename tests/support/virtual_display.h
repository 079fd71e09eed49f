// A private X server for GUI tests: Xvfb on a display number it picks itself (-displayfd), so
// tests can run side by side. Tests skip, saying why, when Xvfb is not installed.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

namespace mimi::testing {

class VirtualDisplay {
 public:
  explicit VirtualDisplay(int width = 1280, int height = 800) {
    if (std::system("command -v Xvfb >/dev/null 2>&1") != 0) {
      problem_ = "Xvfb is not installed (Debian package xvfb)";
      return;
    }
    int fds[2];
    if (::pipe(fds) != 0) {
      problem_ = "no pipe";
      return;
    }
    const std::string screen = std::to_string(width) + "x" + std::to_string(height) + "x24";
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(fds[0]);
      const std::string fd = std::to_string(fds[1]);
      std::freopen("/dev/null", "w", stderr);
      ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(),
               "-nolisten", "tcp", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    // Xvfb writes its number once it is ready, then a newline in a second write: read up to the
    // newline, since closing the pipe before it makes Xvfb exit ("Cannot write display number").
    std::string number;
    char c = 0;
    while (number.size() < 8 && ::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    ::close(fds[0]);
    if (number.empty() || c != '\n') {
      problem_ = "Xvfb did not start";
      return;
    }
    name_ = ":" + number;
    // Xvfb may name its display a moment before clients can connect: wait until one can.
    const std::string probe = "DISPLAY=" + name_ + " xdotool getdisplaygeometry >/dev/null 2>&1";
    bool reachable = false;
    for (int i = 0; i < 400 && !reachable; ++i) {  // up to 20 s on a loaded machine
      reachable = std::system(probe.c_str()) == 0;
      if (!reachable) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!reachable) {
      problem_ = "Xvfb started on " + name_ + " but no client could connect";
      name_.clear();
    }
  }
  ~VirtualDisplay() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;

  bool ok() const { return !name_.empty(); }
  const std::string& problem() const { return problem_; }
  const std::string& name() const { return name_; }
  // A shell prefix that runs a command on this display.
  std::string env() const { return "DISPLAY=" + name_ + " "; }

 private:
  pid_t pid_ = -1;
  std::string name_, problem_;
};

}  // namespace mimi::testing
