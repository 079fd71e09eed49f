#include "app/session_files.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace mimi
