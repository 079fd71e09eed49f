// Runs the mimi executable from a test and captures what it printed.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mimi::testing {

struct CommandResult {
  int status = -1;  // exit status, or -1 if it did not exit normally
  std::string out, err;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The files in dir that an output is written under until it is whole (NAME.partial-PID.EXT).
inline std::vector<std::string> partial_files(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().filename().string().find(".partial-") != std::string::npos)
      found.push_back(entry.path().filename().string());
  return found;
}

// A fresh empty folder under the system temp dir, named after the running test.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mimi_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// args are passed to the shell after the binary path; quote them as a shell would need. env
// ("DISPLAY=:5 ", say) goes before the binary.
inline CommandResult run_mimi(const std::string& args, const std::string& env = "") {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(std::rand());
  const auto out = dir / ("mimi_out_" + tag), err = dir / ("mimi_err_" + tag);
  const std::string command = env + std::string(MIMI_BINARY) + " " + args + " </dev/null >" +
                              out.string() + " 2>" + err.string();
  const int raw = std::system(command.c_str());
  CommandResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.out = read_text(out);
  result.err = read_text(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return result;
}

// Starts mimi with args in the background (stdout and stderr to /dev/null); returns its pid.
inline pid_t spawn_mimi(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<char*> argv{const_cast<char*>(MIMI_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(MIMI_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits for pid; its exit status, or -1 when a signal ended it.
inline int wait_for(pid_t pid) {
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// Lines of text, without the empty last one.
inline int count_lines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  if (!text.empty() && text.back() != '\n') ++lines;
  return lines;
}

// Bad input: one line on stderr naming the problem, status 2, nothing on stdout.
inline void expect_refused(const CommandResult& r, const std::string& message) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace mimi::testing
