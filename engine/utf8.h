// UTF-8 read strictly: what a terminal, a CSV reader or nlohmann::json would take as text.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace mimi {

// The length of the UTF-8 sequence that starts text[i] (1 to 4), or 0 when none does there (a
// Latin-1 byte, an overlong form, a lone continuation byte, a sequence cut short).
std::size_t utf8_sequence_length(const std::string& text, std::size_t i);

// The code points of a UTF-8 text; nullopt when it is not UTF-8.
std::optional<std::u32string> decode_utf8(const std::string& text);

// The text as a terminal should show it on one line: a control character (a newline, an escape
// sequence from a file name or a value) or a byte that is not UTF-8 becomes '?'.
std::string printable_line(const std::string& text);

}  // namespace mimi
