// Wrapping for a text field: Dear ImGui 1.86's multi-line field does not wrap, so a participant's
// answer ran off the box's right edge. A field's text is kept wrapped instead, spaces turned into
// line breaks (the byte count, and so the caret, unchanged); the answer is that text with its
// line breaks turned back into spaces. An answer is one paragraph: a break typed or pasted in
// comes in as a space.
#pragma once

#include <imgui.h>

#include <string>

namespace mimi {

// Re-wraps text (NUL-terminated UTF-8) so that no line is wider than width at the font's size:
// each line break becomes a space again, and each line ends at its last space that fits. A word
// wider than the line keeps a line of its own. Returns whether a byte changed.
bool soft_wrap(char* text, const ImFont* font, float size, float width);

// The answer a wrapped field holds: its line breaks as spaces.
std::string without_soft_wraps(const char* text);

}  // namespace mimi
