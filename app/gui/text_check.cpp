#include "app/gui/text_check.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "app/gui/gui_window.h"

namespace mimi {

namespace {
// Hebrew, Arabic, Syriac, Thaana, N'Ko and their presentation forms.
bool right_to_left(ImWchar c) {
  return (c >= 0x0590 && c <= 0x07FF) || (c >= 0xFB1D && c <= 0xFDFF) ||
         (c >= 0xFE70 && c <= 0xFEFF);
}
}  // namespace

TextProblems find_text_problems(const ParticipantTexts& texts, const ImFont& font) {
  TextProblems problems;
  const nlohmann::json all = texts.to_json();
  for (const auto& [key, text] : all.items()) {
    bool rtl = false;
    for (const ImWchar c : characters_of(text.get_ref<const std::string&>())) {
      if (c >= 0x20 && !font.FindGlyphNoFallback(c)) problems.missing[key].push_back(c);
      rtl |= right_to_left(c);
    }
    if (rtl) problems.right_to_left.push_back(key);
  }
  return problems;
}

ImFontGlyphRangesBuilder glyphs_of(const ParticipantTexts& texts) {
  ImFontGlyphRangesBuilder glyphs;
  glyphs.AddRanges(ImFontAtlas().GetGlyphRangesDefault());
  const nlohmann::json all = texts.to_json();
  for (const auto& [key, text] : all.items())
    glyphs.AddText(text.get_ref<const std::string&>().c_str());
  return glyphs;
}

TextProblems find_text_problems(const ParticipantTexts& texts) {
  ImFontAtlas atlas;
  ImFontGlyphRangesBuilder glyphs = glyphs_of(texts);  // BuildRanges is not const
  ImVector<ImWchar> ranges;
  glyphs.BuildRanges(&ranges);
  const GuiFonts fonts = add_fonts(atlas, ranges.Data, beyond_latin1(glyphs));
  atlas.Build();
  return find_text_problems(texts, *fonts.large);
}

void warn_of_text_problems(const TextProblems& problems) {
  for (const auto& [key, characters] : problems.missing)
    spdlog::warn("participant text '{}' has characters the font cannot show ({}): they show as '?'",
                 key, code_points(characters));
  for (const std::string& key : problems.right_to_left)
    spdlog::warn(
        "participant text '{}' is written right to left: the screens draw it left to right, "
        "letters unjoined",
        key);
}

std::string code_points(const std::vector<ImWchar>& characters) {
  std::string text;
  for (const ImWchar c : characters)
    text += fmt::format("{}U+{:04X}", text.empty() ? "" : " ", static_cast<unsigned>(c));
  return text;
}

}  // namespace mimi
