#include "estimator/csv_line.h"

#include <gtest/gtest.h>

namespace mimi {
namespace {

using Cells = std::vector<std::string>;

TEST(CsvLine, CellsAreTrimmedAndATrailingCommaEndsWithAnEmptyCell) {
  EXPECT_EQ(split_csv_line(" a ,b\t,c\r"), (Cells{"a", "b", "c"}));
  EXPECT_EQ(split_csv_line("a,,b,"), (Cells{"a", "", "b", ""}));
  EXPECT_EQ(split_csv_line(""), (Cells{""}));
}

TEST(CsvLine, QuotesProtectCommasAndADoubledQuoteIsAQuote) {
  EXPECT_EQ(split_csv_line("\"x, y\",\"say \"\"hi\"\"\",z"), (Cells{"x, y", "say \"hi\"", "z"}));
  EXPECT_EQ(split_csv_line("\"unclosed, still one"), (Cells{"unclosed, still one"}));
}

TEST(CsvLine, BlankLinesAndTheByteOrderMark) {
  EXPECT_TRUE(blank_csv_line(" \t\r"));
  EXPECT_FALSE(blank_csv_line(","));
  std::string header = "\xEF\xBB\xBFtheta,reward";
  strip_byte_order_mark(header);
  EXPECT_EQ(header, "theta,reward");
  strip_byte_order_mark(header);
  EXPECT_EQ(header, "theta,reward");
}

}  // namespace
}  // namespace mimi
