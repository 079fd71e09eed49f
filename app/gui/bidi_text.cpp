#include "app/gui/bidi_text.h"

#include <fribidi.h>

#include <algorithm>
#include <new>

namespace mimi {

namespace {
using Chars = std::vector<FriBidiChar>;

Chars decode(const std::string& utf8) {
  Chars out(utf8.size() + 1);
  const FriBidiStrIndex n = fribidi_charset_to_unicode(
      FRIBIDI_CHAR_SET_UTF8, utf8.data(), static_cast<FriBidiStrIndex>(utf8.size()), out.data());
  out.resize(static_cast<std::size_t>(n));
  return out;
}

// Marks that steer the algorithm or the joining but have no glyph of their own (drawn as '?').
bool invisible_control(FriBidiChar c) {
  return c == 0x061C || (c >= 0x200B && c <= 0x200F) || (c >= 0x202A && c <= 0x202E) ||
         (c >= 0x2060 && c <= 0x2069) || c == 0xFEFF;
}

void append_utf8(std::string& out, FriBidiChar c) {
  if (invisible_control(c)) return;
  if (c < 0x80) {
    out += static_cast<char>(c);
  } else if (c < 0x800) {
    out += static_cast<char>(0xC0 | (c >> 6));
    out += static_cast<char>(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    out += static_cast<char>(0xE0 | (c >> 12));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (c >> 18));
    out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  }
}

std::string encode(Chars::const_iterator begin, Chars::const_iterator end) {
  std::string out;
  for (auto c = begin; c != end; ++c) append_utf8(out, *c);
  return out;
}

// One paragraph after the algorithm's levels and Arabic shaping, still in reading order.
struct Paragraph {
  Chars text;
  std::vector<FriBidiCharType> types;
  std::vector<FriBidiLevel> levels;
  FriBidiParType direction = FRIBIDI_PAR_LTR;
};

Paragraph resolve(Chars text) {
  Paragraph p;
  const auto n = static_cast<FriBidiStrIndex>(text.size());
  p.types.resize(text.size());
  p.levels.resize(text.size());
  std::vector<FriBidiBracketType> brackets(text.size());
  std::vector<FriBidiArabicProp> joining(text.size());
  fribidi_get_bidi_types(text.data(), n, p.types.data());
  fribidi_get_bracket_types(text.data(), n, p.types.data(), brackets.data());
  p.direction = FRIBIDI_PAR_ON;  // from the first strong character; left to right if none
  if (fribidi_get_par_embedding_levels_ex(p.types.data(), brackets.data(), n, &p.direction,
                                          p.levels.data()) == 0)
    throw std::bad_alloc();
  fribidi_get_joining_types(text.data(), n, joining.data());
  fribidi_join_arabic(p.types.data(), n, p.levels.data(), joining.data());
  fribidi_shape(FRIBIDI_FLAGS_DEFAULT | FRIBIDI_FLAGS_ARABIC, p.levels.data(), n, joining.data(),
                text.data());
  p.text = std::move(text);
  return p;
}

// The paragraphs of text, split at '\n', with the byte offset each starts at.
template <typename Each>
void for_each_paragraph(const std::string& utf8, Each each) {
  std::size_t start = 0;
  while (true) {
    const std::size_t end = std::min(utf8.find('\n', start), utf8.size());
    each(utf8.substr(start, end - start), start);
    if (end == utf8.size()) return;
    start = end + 1;
  }
}

bool blank(char c) {
  return c == ' ' || c == '\t';
}
}  // namespace

bool has_right_to_left(const std::string& utf8) {
  // Most texts are all ASCII, and stop here.
  if (std::all_of(utf8.begin(), utf8.end(), [](unsigned char c) { return c < 0x80; })) return false;
  const Chars chars = decode(utf8);
  return std::any_of(chars.begin(), chars.end(),
                     [](FriBidiChar c) { return FRIBIDI_IS_RTL(fribidi_get_bidi_type(c)); });
}

std::string shaped(const std::string& utf8) {
  if (!has_right_to_left(utf8)) return utf8;
  std::string out;
  bool first = true;
  for_each_paragraph(utf8, [&](const std::string& paragraph, std::size_t) {
    if (!first) out += '\n';
    first = false;
    const Paragraph p = resolve(decode(paragraph));
    out += encode(p.text.begin(), p.text.end());
  });
  return out;
}

std::string isolated(const std::string& utf8) {
  return "\u2068" + utf8 + "\u2069";
}

std::string joining_forms(const std::string& utf8) {
  std::string out = utf8;
  if (!has_right_to_left(utf8)) return out;
  const std::string tatweel = "\u0640", lam = "\u0644", alef = "\u0627";  // join on both sides
  for (const FriBidiChar c : decode(utf8)) {
    if (!FRIBIDI_IS_ARABIC(fribidi_get_bidi_type(c))) continue;
    std::string one;
    append_utf8(one, c);
    for (const std::string& context :
         {one, tatweel + one, one + tatweel, tatweel + one + tatweel,         // the four positions
          lam + one, tatweel + lam + one, one + alef, tatweel + one + alef})  // lam-alef
      out += shaped(context);
  }
  return out;
}

std::vector<VisualLine> visual_lines(const std::string& utf8, const ImFont* font, float size,
                                     float wrap_width) {
  std::vector<VisualLine> lines;
  for_each_paragraph(utf8, [&](const std::string& paragraph_text, std::size_t paragraph_start) {
    Paragraph p = resolve(decode(paragraph_text));
    // The byte offset in utf8 of each character (a character per lead byte), and one past them.
    std::vector<std::size_t> offset;
    for (std::size_t i = 0; i < paragraph_text.size(); ++i)
      if ((paragraph_text[i] & 0xC0) != 0x80) offset.push_back(paragraph_start + i);
    offset.resize(p.text.size() + 1, paragraph_start + paragraph_text.size());
    // Wrapped as ImGui wraps, on the shaped text in reading order: byte offsets of that UTF-8
    // text map back to characters through first_char.
    std::string logical;
    std::vector<std::size_t> first_char;  // byte -> the character it belongs to
    for (std::size_t i = 0; i < p.text.size(); ++i) {
      append_utf8(logical, p.text[i]);  // nothing for an invisible control
      first_char.resize(logical.size(), i);
    }
    first_char.push_back(p.text.size());
    const bool right_to_left = p.direction == FRIBIDI_PAR_RTL;
    const char* const begin = logical.data();
    const char* const end = begin + logical.size();
    Chars visual = p.text;  // each line is reordered in its own part of it, and so is map
    std::vector<FriBidiStrIndex> map(p.text.size());
    for (std::size_t i = 0; i < map.size(); ++i) map[i] = static_cast<FriBidiStrIndex>(i);
    const char* s = begin;
    do {
      const char* eol =
          font ? font->CalcWordWrapPositionA(size / font->FontSize, s, end, wrap_width) : end;
      if (eol == s && s < end) {  // one character wider than the line: it goes alone
        ++eol;
        while (eol < end && (*eol & 0xC0) == 0x80) ++eol;
      }
      const char* last = eol;
      while (last > s && blank(last[-1])) --last;
      const std::size_t a = first_char[static_cast<std::size_t>(s - begin)],
                        b = first_char[static_cast<std::size_t>(last - begin)];
      if (b > a &&
          fribidi_reorder_line(FRIBIDI_FLAGS_DEFAULT, p.types.data(),
                               static_cast<FriBidiStrIndex>(b - a), static_cast<FriBidiStrIndex>(a),
                               p.direction, p.levels.data(), visual.data(), map.data()) == 0)
        throw std::bad_alloc();  // its only failure
      VisualLine line;
      line.text = encode(visual.begin() + a, visual.begin() + b);
      line.right_to_left = right_to_left;
      line.begin = offset[a];
      for (std::size_t v = a; v < b; ++v) {
        if (invisible_control(visual[v])) continue;  // not drawn, as encode leaves it out
        const auto from = static_cast<std::size_t>(map[v]);
        line.source.push_back(offset[from]);
        line.source_right_to_left.push_back(p.levels[from] % 2 == 1);
      }
      lines.push_back(std::move(line));
      s = eol;
      while (s < end && blank(*s)) ++s;
    } while (s < end);
  });
  return lines;
}

CaretPlace caret_place(const std::vector<VisualLine>& lines, std::size_t cursor) {
  CaretPlace at;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i)
    if (lines[i].begin <= cursor) at.line = i;  // the last line that starts at or before it
  if (at.line < 0) return lines.empty() ? at : CaretPlace{0, 0};
  const VisualLine& line = lines[at.line];
  int after = -1;  // the code point of the last character before the cursor in reading order
  for (int g = 0; g < static_cast<int>(line.source.size()); ++g) {
    if (line.source[g] == cursor) {  // before this character: at its reading start
      at.before = line.source_right_to_left[g] ? g + 1 : g;
      return at;
    }
    if (line.source[g] < cursor && (after < 0 || line.source[g] > line.source[after])) after = g;
  }
  if (after >= 0) at.before = line.source_right_to_left[after] ? after : after + 1;
  return at;
}

std::string visual_text(const std::string& utf8) {
  if (!has_right_to_left(utf8)) return utf8;
  const std::vector<VisualLine> lines = visual_lines(utf8, nullptr, 0, 0);
  std::string out = lines[0].text;  // one line at least, for "" too
  for (std::size_t i = 1; i < lines.size(); ++i) out += '\n' + lines[i].text;
  return out;
}

}  // namespace mimi
