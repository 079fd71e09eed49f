#include "app/gui/text_check.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "app/gui/bidi_text.h"
#include "app/gui/gui_window.h"
#include "engine/utf8.h"

namespace mimi {

namespace {
// The distinct characters of a UTF-8 text beyond U+FFFF, in order.
std::vector<char32_t> beyond_ucs2(const std::string& text) {
  std::vector<char32_t> found;
  for (const char32_t c : decode_utf8(text).value_or(U""))
    if (c > 0xffff && std::find(found.begin(), found.end(), c) == found.end()) found.push_back(c);
  std::sort(found.begin(), found.end());
  return found;
}
}  // namespace

TextProblems find_text_problems(const ParticipantTexts& texts, const ImFont& font) {
  TextProblems problems;
  const nlohmann::json all = texts.to_json();
  for (const auto& [key, value] : all.items()) {
    const std::string& text = value.get_ref<const std::string&>();
    for (const ImWchar c : characters_of(shaped(text)))  // the forms drawn
      if (c >= 0x20 && c != IM_UNICODE_CODEPOINT_INVALID && !font.FindGlyphNoFallback(c))
        problems.missing[key].push_back(c);
    for (const char32_t c : beyond_ucs2(text)) problems.missing[key].push_back(c);
    if (has_right_to_left(text)) problems.right_to_left.push_back(key);
  }
  return problems;
}

ImFontGlyphRangesBuilder glyphs_of(const ParticipantTexts& texts) {
  ImFontGlyphRangesBuilder glyphs;
  glyphs.AddRanges(ImFontAtlas().GetGlyphRangesDefault());
  const nlohmann::json all = texts.to_json();
  for (const auto& [key, text] : all.items())
    glyphs.AddText(shaped(text.get_ref<const std::string&>()).c_str());
  return glyphs;
}

TextProblems find_text_problems(const ParticipantTexts& texts) {
  ImFontAtlas atlas;
  ImFontGlyphRangesBuilder glyphs = glyphs_of(texts);  // BuildRanges is not const
  ImVector<ImWchar> ranges;
  glyphs.BuildRanges(&ranges);
  const GuiFonts fonts = add_fonts(atlas, ranges.Data, needs_fallback(glyphs));
  atlas.Build();
  return find_text_problems(texts, *fonts.large);
}

void warn_of_text_problems(const TextProblems& problems) {
  for (const auto& [key, characters] : problems.missing)
    spdlog::warn("participant text '{}' has characters the font cannot show ({}): they show as '?'",
                 key, code_points(characters));
}

std::string code_points(const std::vector<char32_t>& characters) {
  std::string text;
  for (const char32_t c : characters)
    text += fmt::format("{}U+{:04X}", text.empty() ? "" : " ", static_cast<unsigned>(c));
  return text;
}

}  // namespace mimi
