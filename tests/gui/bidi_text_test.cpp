// Participant texts written right to left, put in the order Dear ImGui draws them (headless).
#include "app/gui/bidi_text.h"

#include <gtest/gtest.h>

#include "support/default_font.h"

namespace mimi {
namespace {

using testing::DefaultFont;

TEST(BidiText, TextWithoutRightToLeftIsLeftAsItIs) {
  for (const std::string text : {"", "Block 3 of 5", "Vielen Dank, Łukasz!", "谢谢 (1/2)"}) {
    EXPECT_FALSE(has_right_to_left(text)) << text;
    EXPECT_EQ(shaped(text), text);
    EXPECT_EQ(visual_text(text), text);
  }
}

TEST(BidiText, HebrewReadsRightToLeftWithNumbersAndBracketsKeptWhole) {
  EXPECT_TRUE(has_right_to_left("שלום"));
  EXPECT_EQ(visual_text("שלום עולם"), "םלוע םולש");
  // A number keeps its digits' order; brackets are mirrored, so they still enclose.
  EXPECT_EQ(visual_text("עמוד 12 מתוך 30"), "30 ךותמ 12 דומע");
  EXPECT_EQ(visual_text("(שלום)"), "(םולש)");
  // An English word inside keeps its own order, at its place in the sentence.
  EXPECT_EQ(visual_text("לחצו Start כדי"), "ידכ Start וצחל");
  // Direction marks steer the algorithm but are not drawn (they would show as '?').
  EXPECT_EQ(visual_text("\u200Fשלום!"), "!םולש");
}

TEST(BidiText, AnIsolatedPathReadsWholeInARightToLeftSentence) {
  // Alone, the path's leading '/' sits between a Hebrew word and the path, so it takes the
  // sentence's direction and moves to the path's other end.
  EXPECT_EQ(visual_text("נשמר בקובץ /tmp/a.sqlite"), "tmp/a.sqlite/ ץבוקב רמשנ");
  EXPECT_EQ(visual_text("נשמר בקובץ " + isolated("/tmp/a.sqlite") + "."),
            "./tmp/a.sqlite ץבוקב רמשנ");
  // A folder named in Hebrew, in an English sentence: the marks are not drawn.
  EXPECT_EQ(visual_text("Saved in " + isolated("/data/נתונים")), "Saved in /data/םינותנ");
}

TEST(BidiText, ArabicLettersTakeTheirJoinedForms) {
  // seen, lam-alef (a mandatory ligature), meem: initial, final ligature, isolated.
  EXPECT_EQ(shaped("سلام"), "\uFEB3\uFEFC\uFEE1");
  EXPECT_EQ(visual_text("سلام"), "\uFEE1\uFEFC\uFEB3");
  // Persian's peh (outside the Arabic block's core letters) joins too: peh initial, alef final.
  EXPECT_EQ(shaped("پا"), "\uFB58\uFE8E");
}

TEST(BidiText, ATypedArabicLetterBringsEveryFormItWillTake) {
  // kaf: isolated, final, initial, medial, as the letters typed next and before join it.
  const std::string kaf = joining_forms("\u0643");
  for (const char* form : {"\uFED9", "\uFEDA", "\uFEDB", "\uFEDC"})
    EXPECT_NE(kaf.find(form), std::string::npos) << form;
  // lam: the lam-alef ligature it makes with an alef typed after it, alone and joined.
  const std::string lam = joining_forms("\u0644");
  EXPECT_NE(lam.find("\uFEFB"), std::string::npos);
  EXPECT_NE(lam.find("\uFEFC"), std::string::npos);
  // alef: only isolated and final (it joins on one side), and the ligature after a lam.
  const std::string alef = joining_forms("\u0627");
  EXPECT_NE(alef.find("\uFE8D"), std::string::npos);
  EXPECT_NE(alef.find("\uFE8E"), std::string::npos);
  EXPECT_NE(alef.find("\uFEFB"), std::string::npos);
  // Hebrew and Latin do not join: the text itself.
  EXPECT_EQ(joining_forms("ש"), "ש");
  EXPECT_EQ(joining_forms("abc"), "abc");
}

TEST(BidiText, EachParagraphHasItsOwnDirection) {
  const std::vector<VisualLine> lines = visual_lines("שלום\nBlock 1\n\nاهلا", nullptr, 0, 0);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].text, "םולש");
  EXPECT_TRUE(lines[0].right_to_left);
  EXPECT_EQ(lines[1].text, "Block 1");
  EXPECT_FALSE(lines[1].right_to_left);
  EXPECT_EQ(lines[2].text, "");
  EXPECT_TRUE(lines[3].right_to_left);
  EXPECT_EQ(visual_text("שלום\nBlock 1"), "םולש\nBlock 1");
  EXPECT_EQ(shaped("\nسلام\n"), "\n\uFEB3\uFEFC\uFEE1\n");  // empty paragraphs kept
}

TEST(BidiText, LinesAreWrappedInReadingOrderThenEachReordered) {
  const DefaultFont f;
  // 5 words of 4 letters, 7 px each: two words (63 px) fit in 70 px, three (98 px) do not.
  const std::vector<VisualLine> lines = visual_lines("אבגד הוזח טיכל מנסע פצקר", f.font, 13, 70);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "חזוה דגבא");  // the first words read come first, at the top
  EXPECT_EQ(lines[1].text, "עסנמ לכיט");
  EXPECT_EQ(lines[2].text, "רקצפ");
  for (const VisualLine& line : lines) EXPECT_TRUE(line.right_to_left);
  // A word wider than the line is broken, never dropped.
  const std::vector<VisualLine> narrow = visual_lines("אבגדהוזחטי", f.font, 13, 30);
  std::string all;  // the lines' letters, the last line's first: the whole word, as drawn
  for (const VisualLine& line : narrow) all = line.text + all;
  EXPECT_GT(narrow.size(), 1u);
  EXPECT_EQ(all, visual_text("אבגדהוזחטי"));
}

// The caret of a typed answer: ImGui gives a byte offset in reading order; it stands where the
// next letter will appear, counted in code points of the line as drawn.
TEST(BidiText, TheCaretStandsWhereTheNextLetterGoes) {
  const auto at = [](const std::string& text, std::size_t cursor, const ImFont* font = nullptr,
                     float width = 0) {
    const CaretPlace c = caret_place(visual_lines(text, font, 13, width), cursor);
    return std::make_pair(c.line, c.before);
  };
  using Place = std::pair<int, int>;
  // "שלום" is drawn "םולש": before its first letter is the line's right end, after its last
  // letter its left end; before lamed (bytes 2..3), right of it.
  EXPECT_EQ(at("שלום", 0), Place(0, 4));
  EXPECT_EQ(at("שלום", 2), Place(0, 3));
  EXPECT_EQ(at("שלום", 8), Place(0, 0));
  // An English word in it reads left to right: "Start םולש".
  EXPECT_EQ(at("שלום Start", 9), Place(0, 0));   // before the S
  EXPECT_EQ(at("שלום Start", 14), Place(0, 5));  // after the last t
  EXPECT_EQ(at("Start", 2), Place(0, 2));        // left to right text: as ImGui counts
  // Paragraphs: the end of the first ('\n' at byte 4), then the start of the second.
  EXPECT_EQ(at("אב\nגד", 4), Place(0, 0));
  EXPECT_EQ(at("אב\nגד", 5), Place(1, 2));
  // A wrapped line: the third word (bytes 18..25) is the second line (5 words of 4 letters, 7 px
  // each), drawn "לכיט".
  const DefaultFont f;
  EXPECT_EQ(at("אבגד הוזח טיכל", 18, f.font, 70), Place(1, 4));  // before tet
  EXPECT_EQ(at("אבגד הוזח טיכל", 20, f.font, 70), Place(1, 3));  // before yod
  EXPECT_EQ(at("אבגד הוזח טיכל", 17, f.font, 70), Place(0, 0));  // at the blank the first ends at
  // The lam-alef ligature is one glyph for two letters: before either letter, at its right edge;
  // before the meem after it, at its left edge.
  EXPECT_EQ(at("سلام", 2), Place(0, 2));
  EXPECT_EQ(at("سلام", 4), Place(0, 2));
  EXPECT_EQ(at("سلام", 6), Place(0, 1));
  EXPECT_EQ(caret_place({}, 0).line, -1);
}

}  // namespace
}  // namespace mimi
