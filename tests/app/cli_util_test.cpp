#include "app/cli_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "app/partial_file.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

TEST(CliUtil, FixedPrintsAZeroWithoutASignAndAnUndefinedNumberAsADash) {
  EXPECT_EQ(fixed(0.12345, 3), "0.123");
  EXPECT_EQ(fixed(-0.12345, 3), "-0.123");
  EXPECT_EQ(fixed(-0.0001, 3), "0.000");  // an MI of zero printed "-0.000"
  EXPECT_EQ(fixed(-0.0, 2), "0.00");
  EXPECT_EQ(fixed(-2.0, 0), "-2");
  EXPECT_EQ(fixed(NAN, 3), "-");
}

// A temporary name no file had, made here, so that a file of the user's is never replaced.
TEST(PartialFile, IsANameNoFileHadYetAndIsGoneUnlessRenamed) {
  const auto dir = testing::scratch_dir("partial_file");
  const std::string target = (dir / "steps.csv").string();
  const auto named = [&](const std::string& tail) {
    return (dir / ("steps.partial-" + std::to_string(::getpid()) + tail + ".csv")).string();
  };
  std::ofstream(named("")) << "kept";
  {
    const PartialFile first(target);
    EXPECT_EQ(first.path(), named("-2"));
    EXPECT_TRUE(std::filesystem::exists(first.path()));  // made, empty
    const PartialFile second(target);
    EXPECT_EQ(second.path(), named("-3"));
  }
  EXPECT_FALSE(std::filesystem::exists(named("-2")));  // not renamed: removed
  EXPECT_FALSE(std::filesystem::exists(named("-3")));
  EXPECT_THROW(PartialFile((dir / "no_folder" / "x.csv").string()), UsageError);

  write_file_atomically(target, "a,b\n");
  EXPECT_EQ(testing::read_text(target), "a,b\n");
  EXPECT_EQ(testing::read_text(named("")), "kept");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 2);
}

}  // namespace
}  // namespace mimi
