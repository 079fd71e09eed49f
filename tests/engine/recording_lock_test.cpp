#include "engine/recording_lock.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>

#include "support/run_mimi.h"

namespace mimi {
namespace {

TEST(RecordingLock, OneHolderAtATimeAndReleasedWithIt) {
  const auto dir = testing::scratch_dir("recording_lock");
  const std::string path = (dir / "s.sqlite").string();
  EXPECT_FALSE(recording_in_use(path));  // no lock file yet
  std::optional<RecordingLock> first;
  first.emplace(path);
  EXPECT_TRUE(std::filesystem::exists(lock_path_for(path)));
  EXPECT_TRUE(recording_in_use(path));
  EXPECT_THROW(RecordingLock second(path), std::invalid_argument);
  RecordingLock moved(std::move(*first));
  first.reset();  // the moved-from lock releases nothing
  EXPECT_TRUE(recording_in_use(path));
  EXPECT_THROW(RecordingLock second(path), std::invalid_argument);
}

TEST(RecordingLock, FreedWhenItsHolderEnds) {
  const auto dir = testing::scratch_dir("recording_lock_free");
  const std::string path = (dir / "s.sqlite").string();
  { RecordingLock held(path); }
  EXPECT_FALSE(recording_in_use(path));
  EXPECT_NO_THROW(RecordingLock again(path));
}

TEST(RecordingLock, AFolderThatCannotHoldTheLockIsAClearError) {
  const auto dir = testing::scratch_dir("recording_lock_bad");
  try {
    RecordingLock lock((dir / "missing" / "s.sqlite").string());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open its lock file"), std::string::npos);
  }
}

}  // namespace
}  // namespace mimi
