// ImGui's own font, built without a window, for headless tests of text layout: 7 pixels a
// character at size 13 (a character the font lacks takes the fallback's width).
#pragma once

#include <imgui.h>

namespace mimi::testing {

struct DefaultFont {
  ImFontAtlas atlas;
  ImFont* font = nullptr;
  DefaultFont() {
    font = atlas.AddFontDefault();
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    atlas.GetTexDataAsAlpha8(&pixels, &w, &h);
  }
};

}  // namespace mimi::testing
