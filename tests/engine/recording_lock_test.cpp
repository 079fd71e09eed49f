#include "engine/recording_lock.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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

// The lock is on the lock file's path: deleted by hand while a session ran, a second session
// could take the recording beside the first. The holder sees it before its next write.
TEST(RecordingLock, ALockFileDeletedIsMadeAgainUnlessAnotherSessionHasTakenIt) {
  const auto dir = testing::scratch_dir("recording_lock_deleted");
  const std::string path = (dir / "s.sqlite").string();
  std::ofstream(path) << "a recording";
  RecordingLock held(path);
  EXPECT_EQ(held.check(), "");
  std::filesystem::remove(lock_path_for(path));
  EXPECT_FALSE(recording_in_use(path));
  EXPECT_EQ(held.check(), "");  // nobody else: made again, and held
  EXPECT_TRUE(recording_in_use(path));
  EXPECT_THROW(RecordingLock second(path), std::invalid_argument);

  std::filesystem::remove(lock_path_for(path));
  const RecordingLock second(path);  // in the moment the file was missing
  EXPECT_NE(held.check().find("another session holds the recording"), std::string::npos);
}

// A recording moved (with its -wal) or replaced while its session runs is no longer the file
// the lock guards: another session could resume it under its new name.
TEST(RecordingLock, ARecordingMovedOrReplacedIsNoLongerGuarded) {
  const auto dir = testing::scratch_dir("recording_lock_moved");
  const std::string path = (dir / "s.sqlite").string();
  std::ofstream(path) << "a recording";
  RecordingLock held(path);
  EXPECT_EQ(held.check(), "");
  std::filesystem::rename(path, dir / "m.sqlite");
  EXPECT_NE(held.check().find("was moved or deleted"), std::string::npos);
  std::ofstream(path) << "another file";
  EXPECT_NE(held.check().find("was replaced"), std::string::npos);
  std::filesystem::remove(path);
  std::filesystem::rename(dir / "m.sqlite", path);  // put back
  EXPECT_EQ(held.check(), "");
}

}  // namespace
}  // namespace mimi
