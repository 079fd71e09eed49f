#include "engine/json_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mimi {

std::string json_error_text(const nlohmann::json::exception& error) {
  std::string text = error.what();
  if (const auto tag = text.find("] "); text.rfind("[json.exception.", 0) == 0 && tag != text.npos)
    text.erase(0, tag + 2);
  if (text.rfind("parse error ", 0) == 0) text.erase(0, 12);
  if (const auto quote = text.find("; last read:"); quote != text.npos) text.resize(quote);
  constexpr std::size_t kMost = 160;
  if (text.size() > kMost) text = text.substr(0, kMost) + "...";
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  return text;
}

nlohmann::json read_json_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::invalid_argument(path + ": a folder, not " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read " + what);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  try {
    return nlohmann::json::parse(bytes.str());
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e400
    const std::string why = json_error_text(e);
    throw std::invalid_argument(path + ": not valid JSON" + (why.rfind("at ", 0) ? ": " : " ") +
                                why);
  }
}

}  // namespace mimi
