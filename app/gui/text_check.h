// Whether the fonts can show a study's participant texts: characters no font here has (ImGui
// draws them as '?'), and those beyond U+FFFF, which this ImGui cannot draw at all (an emoji
// shows as U+FFFD). Texts written right to left are listed too, for the researcher to look at
// (they are drawn right to left, Arabic letters joined: bidi_text.h). The app checks the fonts it
// draws with when a session starts; `mimi texts` checks a translation before any session, with
// fonts of its own.
#pragma once

#include <imgui.h>

#include <map>
#include <string>
#include <vector>

#include "engine/participant_texts.h"

namespace mimi {

struct TextProblems {
  std::map<std::string, std::vector<char32_t>> missing;  // key: the characters no font has
  std::vector<std::string> right_to_left;                // keys, in key order: not a problem
  bool none() const { return missing.empty(); }
};

// Against a font that is built and holds the texts' characters as far as it can.
TextProblems find_text_problems(const ParticipantTexts& texts, const ImFont& font);
// Against the fonts the app would load for these texts (built here, no window needed).
TextProblems find_text_problems(const ParticipantTexts& texts);

// The texts' characters as drawn (Arabic letters in their joined forms), with ImGui's default
// Latin-1: what the fonts are built to hold.
ImFontGlyphRangesBuilder glyphs_of(const ParticipantTexts& texts);

// One warning line a problem.
void warn_of_text_problems(const TextProblems& problems);

// "U+5099 U+6E96"
std::string code_points(const std::vector<char32_t>& characters);

}  // namespace mimi
