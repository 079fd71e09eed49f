// A private X server for GUI tests, on a display number it picks itself (-displayfd), so tests
// can run side by side: Xvfb with one screen, or (two_monitors) Xorg's dummy driver with two
// monitors side by side on one screen, as a desktop with a second monitor has them. Tests skip,
// saying why, when the server is not installed or cannot start.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace mimi::testing {

class VirtualDisplay {
 public:
  explicit VirtualDisplay(int width = 1280, int height = 800) {
    if (std::system("command -v Xvfb >/dev/null 2>&1") != 0) {
      problem_ = "Xvfb is not installed (Debian package xvfb)";
      return;
    }
    const std::string screen = std::to_string(width) + "x" + std::to_string(height) + "x24";
    start({"Xvfb", "-screen", "0", screen, "-nolisten", "tcp"});
  }

  // Two monitors of 1024x768, display 0 on the left and display 1 right of it. dir holds the
  // server's config and log.
  static VirtualDisplay two_monitors(const std::filesystem::path& dir) {
    return VirtualDisplay(dir);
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
  explicit VirtualDisplay(const std::filesystem::path& dir) {
    const bool installed =
        std::system("command -v Xorg >/dev/null 2>&1 && command -v xrandr >/dev/null 2>&1") == 0 &&
        std::filesystem::exists("/usr/lib/xorg/modules/drivers/dummy_drv.so");
    if (!installed) {
      problem_ =
          "Xorg's dummy driver or xrandr is not installed (Debian packages xserver-xorg-core, "
          "xserver-xorg-video-dummy, x11-xserver-utils)";
      return;
    }
    if (::geteuid() != 0) {
      problem_ = "Xorg with the dummy driver needs root here";
      return;
    }
    const auto config = dir / "xorg.conf";
    std::ofstream(config) << "Section \"Device\"\n  Identifier \"dummy\"\n  Driver \"dummy\"\n"
                             "  VideoRam 256000\nEndSection\n"
                             "Section \"Screen\"\n  Identifier \"screen\"\n  Device \"dummy\"\n"
                             "  DefaultDepth 24\n  SubSection \"Display\"\n    Depth 24\n"
                             "    Virtual 2048 768\n  EndSubSection\nEndSection\n";
    start({"Xorg", "-config", config.string(), "-logfile", (dir / "xorg.log").string(), "-noreset",
           "-nolisten", "tcp"});
    if (!ok()) return;
    // The driver has 16 outputs, the first one on: give the second the same mode, to its right.
    const std::string xrandr = env() + "xrandr >/dev/null 2>&1 ";
    const bool laid_out =
        std::system((xrandr + "--addmode DUMMY1 1024x768").c_str()) == 0 &&
        std::system((xrandr + "--output DUMMY0 --mode 1024x768 --pos 0x0").c_str()) == 0 &&
        std::system((xrandr + "--output DUMMY1 --mode 1024x768 --right-of DUMMY0").c_str()) == 0 &&
        // A plain query probes the outputs again: until one does, the server still reports
        // DUMMY1 as disconnected to clients that only read the current state, as SDL does.
        std::system(xrandr.c_str()) == 0;
    if (!laid_out) {
      problem_ = "xrandr could not put two monitors on " + name_;
      name_.clear();
    }
  }

  // Starts the server (argv, without -displayfd) and waits until a client can connect.
  void start(std::vector<std::string> argv) {
    int fds[2];
    if (::pipe(fds) != 0) {
      problem_ = "no pipe";
      return;
    }
    argv.insert(argv.begin() + 1, {"-displayfd", std::to_string(fds[1])});
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(fds[0]);
      std::freopen("/dev/null", "w", stderr);
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    // The server writes its number once it is ready, then a newline in a second write: read up
    // to the newline, since closing the pipe before it makes Xvfb exit ("Cannot write display
    // number").
    std::string number;
    char c = 0;
    while (number.size() < 8 && ::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    ::close(fds[0]);
    if (number.empty() || c != '\n') {
      problem_ = argv[0] + " did not start";
      return;
    }
    name_ = ":" + number;
    // The server may name its display a moment before clients can connect: wait until one can.
    const std::string probe = env() + "xdotool getdisplaygeometry >/dev/null 2>&1";
    bool reachable = false;
    for (int i = 0; i < 400 && !reachable; ++i) {  // up to 20 s on a loaded machine
      reachable = std::system(probe.c_str()) == 0;
      if (!reachable) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!reachable) {
      problem_ = argv[0] + " started on " + name_ + " but no client could connect";
      name_.clear();
    }
  }

  pid_t pid_ = -1;
  std::string name_, problem_;
};

}  // namespace mimi::testing
