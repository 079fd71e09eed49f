#include "engine/utf8.h"

#include <gtest/gtest.h>

namespace mimi {
namespace {

TEST(Utf8, EachSequenceIsMeasuredAndDecoded) {
  const std::string text = "a\xc3\xa9\xe2\x80\xae\xf0\x9f\x91\x8d";  // a, é, U+202E, U+1F44D
  EXPECT_EQ(utf8_sequence_length(text, 0), 1u);
  EXPECT_EQ(utf8_sequence_length(text, 1), 2u);
  EXPECT_EQ(utf8_sequence_length(text, 3), 3u);
  EXPECT_EQ(utf8_sequence_length(text, 6), 4u);
  EXPECT_EQ(utf8_sequence_length(text, 2), 0u);  // a continuation byte starts nothing
  EXPECT_EQ(decode_utf8(text), std::u32string(U"a\u00e9\u202e\U0001f44d"));
  EXPECT_EQ(decode_utf8(""), std::u32string());
}

TEST(Utf8, WhatIsNotUtf8IsRefused) {
  for (const std::string bad : {"caf\xe9", "\xc3", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80",
                                "\xf4\x90\x80\x80", "\xf5\x80\x80\x80", "\x80", "ab\xe2\x80"})
    EXPECT_EQ(decode_utf8(bad), std::nullopt) << bad;
}

}  // namespace
}  // namespace mimi
