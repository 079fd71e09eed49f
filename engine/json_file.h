// JSON files that people write by hand: study configs, translations, parameter spaces.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace mimi {

// The bytes of the file at path. Throws std::invalid_argument naming the file and `what` it
// should be when it is missing, a folder, not a regular file (a FIFO would block the read for
// ever, a device never ends) or cannot be read.
std::string read_regular_file(const std::string& path, const std::string& what);

// The document in the file at path. Throws std::invalid_argument naming the file and `what` it
// should be ("a study config") as read_regular_file does, and naming the line and
// column when it is not valid JSON.
nlohmann::json read_json_file(const std::string& path, const std::string& what);

// A parse error as one short line: "at line 3, column 7: syntax error ...". nlohmann's own message
// ends by quoting the bytes last read, which in a damaged file may be long or not text at all.
std::string json_error_text(const nlohmann::json::exception& error);

}  // namespace mimi
