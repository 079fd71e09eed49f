// One line of a CSV file as spreadsheets and pandas write it.
#pragma once

#include <string>
#include <vector>

namespace mimi {

// The cells of one line, each trimmed of spaces, tabs and a carriage return. Double quotes
// protect commas ("a,b" is one cell) and "" inside them is a quote. A trailing comma ends with an
// empty cell.
std::vector<std::string> split_csv_line(const std::string& line);

// True when the line holds nothing but spaces, tabs and a carriage return.
bool blank_csv_line(const std::string& line);

// Removes the UTF-8 byte order mark that Excel writes before the header, if text starts with it.
void strip_byte_order_mark(std::string& text);

}  // namespace mimi
