// Participant text written right to left (Hebrew, Arabic, Persian, Urdu) made drawable by Dear
// ImGui, which draws code points left to right, one glyph each. FriBidi runs the Unicode
// bidirectional algorithm on each paragraph, gives Arabic letters their joined presentation forms
// (which DejaVu Sans has), wraps the lines in reading order and puts each in visual order.
// Text without a right-to-left character is left exactly as it is.
#pragma once

#include <imgui.h>

#include <string>
#include <vector>

namespace mimi {

// Whether the text has a character of a right-to-left script (Hebrew, Arabic, Syriac, Thaana,
// N'Ko and their presentation forms).
bool has_right_to_left(const std::string& utf8);

// The characters that drawing the text takes, Arabic letters in their joined forms, in reading
// order: what a font atlas must hold for it.
std::string shaped(const std::string& utf8);

// Every form the text's Arabic letters can take as more is typed around them (isolated, initial,
// medial, final, and the lam-alef ligatures), with the text itself: what a font atlas must hold
// for text a participant types one letter at a time.
std::string joining_forms(const std::string& utf8);

// The text marked to be ordered on its own, by its own first strong character (U+2068 ... U+2069,
// which are not drawn): a path or a name put into a sentence written right to left reads whole.
std::string isolated(const std::string& utf8);

struct VisualLine {
  std::string text;            // UTF-8, left to right as drawn
  bool right_to_left = false;  // its paragraph's direction: align it right
  // Where it came from, for a caret: the byte offset (in the text given) of its first character,
  // and for each code point of text, the offset of the character it draws and whether that reads
  // right to left.
  std::size_t begin = 0;
  std::vector<std::size_t> source;
  std::vector<bool> source_right_to_left;
};

// The lines of the text as drawn, each paragraph ('\n') wrapped at wrap_width in font at size
// (no wrapping without a font), its direction from its first strong character.
std::vector<VisualLine> visual_lines(const std::string& utf8, const ImFont* font, float size,
                                     float wrap_width);

// Where a caret at byte offset cursor (of the text lines were made from) stands: on line, left of
// the first `before` code points of its text. A caret before a character that reads right to left
// stands at its right edge; at a line's end, it stands after the line's last character in
// reading order. {-1, 0} without lines.
struct CaretPlace {
  int line = -1;
  int before = 0;
};
CaretPlace caret_place(const std::vector<VisualLine>& lines, std::size_t cursor);

// The text as drawn on one line a paragraph, for labels and buttons.
std::string visual_text(const std::string& utf8);

}  // namespace mimi
