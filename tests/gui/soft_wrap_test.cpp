// A text field's answer kept wrapped at the field's width (headless, ImGui's own font).
#include "app/gui/soft_wrap.h"

#include <gtest/gtest.h>

#include <string>

#include "support/default_font.h"

namespace mimi {
namespace {

using testing::DefaultFont;

// The text wrapped at `chars` characters of the default font.
std::string wrapped(std::string text, int chars) {
  static const DefaultFont f;
  text.push_back('\0');
  soft_wrap(text.data(), f.font, 13, 7.0f * chars);
  text.pop_back();
  return text;
}

TEST(SoftWrap, EachLineEndsAtItsLastSpaceThatFits) {
  EXPECT_EQ(wrapped("I moved the mouse the other way", 12), "I moved the\nmouse the\nother way");
  EXPECT_EQ(wrapped("I moved the mouse the other way", 80), "I moved the mouse the other way");
  // A line may fill the width exactly.
  EXPECT_EQ(wrapped("abcd efgh", 9), "abcd efgh");
  EXPECT_EQ(wrapped("abcd efgh", 8), "abcd\nefgh");
  EXPECT_EQ(wrapped("", 8), "");
}

TEST(SoftWrap, AWordWiderThanTheLineKeepsALineOfItsOwn) {
  EXPECT_EQ(wrapped("a counterclockwise turn", 6), "a\ncounterclockwise\nturn");
  EXPECT_EQ(wrapped("counterclockwise", 6), "counterclockwise");
}

TEST(SoftWrap, ReWrappingMovesTheBreaksAndKeepsEveryByte) {
  const std::string text = "the cursor went left when I pushed up, so I turned my hand";
  for (const int chars : {5, 11, 17, 30}) {
    const std::string once = wrapped(text, chars);
    EXPECT_EQ(once.size(), text.size());
    EXPECT_EQ(without_soft_wraps(once.c_str()), text);
    EXPECT_EQ(wrapped(once, chars), once) << "wrapping is settled after once";
    EXPECT_EQ(wrapped(once, 200), text) << "a wider field takes the breaks out";
  }
  // Spaces at a break stay spaces: only one of them becomes the break.
  EXPECT_EQ(wrapped("abc  def", 4), "abc \ndef");
}

TEST(SoftWrap, ReportsWhetherItChangedTheText) {
  const DefaultFont f;
  char text[] = "one two three";
  EXPECT_TRUE(soft_wrap(text, f.font, 13, 7.0f * 8));
  EXPECT_STREQ(text, "one two\nthree");
  EXPECT_FALSE(soft_wrap(text, f.font, 13, 7.0f * 8));
  EXPECT_TRUE(soft_wrap(text, f.font, 13, 7.0f * 40));
  EXPECT_STREQ(text, "one two three");
}

TEST(SoftWrap, MultiByteLettersAreMeasuredWhole) {
  // Each Ł or é is one (fallback-width) glyph of two bytes; nothing is split inside one.
  const std::string text = "Łódź é Łódź";
  const std::string once = wrapped(text, 6);
  EXPECT_EQ(once, "Łódź é\nŁódź");
  EXPECT_EQ(without_soft_wraps(once.c_str()), text);
}

}  // namespace
}  // namespace mimi
