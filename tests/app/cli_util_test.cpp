#include "app/cli_util.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace mimi
