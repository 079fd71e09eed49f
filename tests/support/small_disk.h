// A small tmpfs for the tests of what happens when the disk fills up. Mounting needs root; where
// it is refused, SmallDisk::mounted is false and the test skips, saying so.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/run_mimi.h"

namespace mimi::testing {

// A tmpfs of the given size ("160k") at dir, unmounted when the test ends.
struct SmallDisk {
  std::filesystem::path dir;
  bool mounted = false;
  SmallDisk(std::filesystem::path at, const std::string& size) : dir(std::move(at)) {
    std::filesystem::create_directories(dir);
    mounted = shell("mount -t tmpfs -o size=" + size + " tmpfs " + dir.string() + " 2>/dev/null");
  }
  bool grow(const std::string& size) const {
    return shell("mount -o remount,size=" + size + " " + dir.string());
  }
  ~SmallDisk() {
    if (mounted) shell("umount " + dir.string());
  }
  static bool shell(const std::string& command) { return std::system(command.c_str()) == 0; }
};

// scratch_dir(name), first unmounting a SmallDisk at name/small that a crashed run left behind
// (clearing the folder would fail on it).
inline std::filesystem::path small_disk_scratch_dir(const std::string& name) {
  SmallDisk::shell(
      "umount " +
      (std::filesystem::temp_directory_path() / ("mimi_test_" + name) / "small").string() +
      " 2>/dev/null");
  return scratch_dir(name);
}

}  // namespace mimi::testing
