#include "app/gui/soft_wrap.h"

#include <algorithm>
#include <cstring>
#include <optional>

namespace mimi {

bool soft_wrap(char* text, const ImFont* font, float size, float width) {
  const std::size_t n = std::strlen(text);
  const std::string before(text, n);
  std::replace(text, text + n, '\n', ' ');
  std::size_t line = 0;              // where the line being filled starts
  std::optional<std::size_t> space;  // its last space so far
  for (std::size_t i = 0; i <= n; ++i) {
    if (i < n && text[i] != ' ') continue;
    // text[line, i) ends with a whole word; past the width, that word starts the next line.
    if (space && font->CalcTextSizeA(size, FLT_MAX, 0, text + line, text + i).x > width) {
      text[*space] = '\n';
      line = *space + 1;
    }
    space = i;
  }
  return before != text;
}

std::string without_soft_wraps(const char* text) {
  std::string out = text;
  std::replace(out.begin(), out.end(), '\n', ' ');
  return out;
}

}  // namespace mimi
