#include "app/session_files.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/small_disk.h"

namespace mimi {
namespace {

TEST(SessionFiles, LowSpaceWarningSaysWhatIsFreeAndWhatASessionNeeds) {
  const auto dir = testing::small_disk_scratch_dir("low_space");
  EXPECT_EQ(low_space_warning(dir.string(), "lander", false), "");  // the scratch disk has room
  const testing::SmallDisk disk(dir / "small", "200k");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (it needs root)";
  const std::string lander = low_space_warning(disk.dir.string(), "lander", false);
  EXPECT_EQ(lander.rfind("only 0.2 MB free for " + disk.dir.string(), 0), 0u) << lander;
  EXPECT_NE(lander.find("a lander session records about 20 MB"), std::string::npos) << lander;
  // A data folder the session has yet to make is on the disk of its nearest existing parent.
  const std::string cursor = low_space_warning((disk.dir / "new" / "p1").string(), "cursor", false);
  EXPECT_NE(cursor.find("0.2 MB free"), std::string::npos) << cursor;
  EXPECT_NE(cursor.find("a cursor session records about 7 MB"), std::string::npos) << cursor;
  EXPECT_NE(low_space_warning(disk.dir.string(), "lander", true).find("camera video"),
            std::string::npos);
}

// Two sessions of a participant started within the same second are two recordings, never a
// refusal to start; a name left by a recording deleted without its WAL is not reused either.
TEST(SessionFiles, ANewRecordingsNameIsFreeEvenWithinTheSameSecond) {
  const auto dir = testing::scratch_dir("new_names");
  const std::string stamp = "20261217-035533";
  const std::string first = new_recording_path(dir.string(), 3, "cursor", stamp);
  EXPECT_EQ(first, (dir / "p3_cursor_20261217-035533.sqlite").string());
  std::ofstream(first) << "x";
  const std::string second = new_recording_path(dir.string(), 3, "cursor", stamp);
  EXPECT_EQ(second, (dir / "p3_cursor_20261217-035533-2.sqlite").string());
  std::ofstream(second + "-wal") << "x";
  EXPECT_EQ(new_recording_path(dir.string(), 3, "cursor", stamp),
            (dir / "p3_cursor_20261217-035533-3.sqlite").string());
  EXPECT_EQ(new_recording_path(dir.string(), 4, "cursor", stamp),
            (dir / "p4_cursor_20261217-035533.sqlite").string());
}

void write_bytes(const std::filesystem::path& p, std::size_t n) {
  std::ofstream(p, std::ios::binary) << std::string(n, 'x');
}

TEST(SessionFiles, DiskUseCountsTheSessionsFilesAndWhatIsLeft) {
  const auto dir = testing::small_disk_scratch_dir("disk_use");
  write_bytes(dir / "p1.sqlite", 300000);
  write_bytes(dir / "p1.sqlite-wal", 100000);
  write_bytes(dir / "p1.sqlite.camera-1.avi", 200000);
  write_bytes(dir / "p1.log", 50000);      // not the recording's
  write_bytes(dir / "p2.sqlite", 900000);  // another session
  const std::string recording = (dir / "p1.sqlite").string();
  SessionDiskUse u = session_disk_use(recording, "cursor", 90, 360);
  EXPECT_DOUBLE_EQ(u.written_mb, 0.6);
  // A quarter of a cursor session (7 MB) is done; the video so far (0.2 MB) grows with it.
  EXPECT_NEAR(u.remaining_mb, 7.0 * 270 / 360 + 0.2 * 3, 1e-9);
  EXPECT_GT(u.free_mb, 2 * u.remaining_mb);
  EXPECT_FALSE(u.low());
  EXPECT_NEAR(session_disk_use(recording, "lander", 0, 235).remaining_mb, 20.0, 1e-9);
  EXPECT_EQ(session_disk_use(recording, "cursor", 360, 360).remaining_mb, 0);
  u = session_disk_use((dir / "gone" / "p1.sqlite").string(), "cursor", 5, 360);
  EXPECT_EQ(u.free_mb, -1);
  EXPECT_EQ(u.written_mb, 0);
  EXPECT_FALSE(u.low());

  const testing::SmallDisk disk(dir / "small", "4m");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (it needs root)";
  write_bytes(disk.dir / "p1.sqlite", 1000000);
  const std::string small = (disk.dir / "p1.sqlite").string();
  u = session_disk_use(small, "cursor", 180, 360);  // 3 MB free for 3.5 MB to come
  EXPECT_NEAR(u.free_mb, 3.2, 0.1);
  EXPECT_TRUE(u.low());
  EXPECT_FALSE(session_disk_use(small, "cursor", 300, 360).low());  // for 1.2 MB
}

}  // namespace
}  // namespace mimi
