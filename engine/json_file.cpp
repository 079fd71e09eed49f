#include "engine/json_file.h"

#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <vector>

#include "engine/path_kind.h"
#include "engine/utf8.h"

namespace mimi {

std::string json_error_text(const nlohmann::json::exception& error) {
  std::string text = error.what();
  if (const auto tag = text.find("] "); text.rfind("[json.exception.", 0) == 0 && tag != text.npos)
    text.erase(0, tag + 2);
  if (text.rfind("parse error ", 0) == 0) text.erase(0, 12);
  if (const auto quote = text.find("; last read:"); quote != text.npos) text.resize(quote);
  constexpr std::size_t kMost = 160;
  if (text.size() > kMost) text = text.substr(0, kMost) + "...";
  return printable_line(text);
}

std::string read_regular_file(const std::string& path, const std::string& what) {
  const PathKind kind = path_kind(path);
  if (kind == PathKind::nothing)
    throw std::invalid_argument(path + ": cannot read " + what + " (no such file)");
  if (kind == PathKind::folder) throw std::invalid_argument(path + ": a folder, not " + what);
  if (kind != PathKind::regular_file)
    throw std::invalid_argument(path + ": not a regular file, so not " + what);
  std::ifstream in(path, std::ios::binary);
  in.exceptions(std::ios::badbit);
  try {
    if (!in) throw std::ios::failure("open");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios::failure&) {  // permissions, or a read error (/proc/self/mem)
    throw std::invalid_argument(path + ": cannot read " + what);
  }
}

nlohmann::json read_json_file(const std::string& path, const std::string& what) {
  const std::string bytes = read_regular_file(path, what);
  // A key written twice in one object would silently take its last value (a "task" pasted in
  // twice, say): each object's keys so far, innermost last.
  std::vector<std::set<std::string>> keys;
  std::string twice;
  const auto check_keys = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end) keys.pop_back();
    if (event == Event::key && !keys.back().insert(parsed.get<std::string>()).second &&
        twice.empty())
      twice = parsed.get<std::string>();
    return true;
  };
  try {
    nlohmann::json document = nlohmann::json::parse(bytes, check_keys);
    if (!twice.empty())
      throw std::invalid_argument(path + ": the key \"" + twice +
                                  "\" is written twice in one object: which value is meant?");
    return document;
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e400
    const std::string why = json_error_text(e);
    throw std::invalid_argument(path + ": not valid JSON" + (why.rfind("at ", 0) ? ": " : " ") +
                                why);
  }
}

}  // namespace mimi
