#include "app/cli_util.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/partial_file.h"
#include "engine/path_kind.h"

namespace mimi {

namespace {
// A report's JSON text. File names are bytes, not always UTF-8 (a folder copied from an old
// drive): such a byte shows as U+FFFD where nlohmann would refuse the whole report.
std::string json_text(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void print_plain(const nlohmann::json& value, const std::string& prefix) {
  if (value.is_object()) {
    for (const auto& [key, item] : value.items())
      print_plain(item, prefix.empty() ? key : prefix + "." + key);
    return;
  }
  std::cout << prefix << ": " << json_text(value) << "\n";
}
}  // namespace

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  // -0.0001 at 3 digits is "-0.000": a zero has no sign.
  const std::string text = buf;
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) return text.substr(1);
  return text;
}

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

void print_report(const nlohmann::json& report, bool as_json) {
  if (as_json)
    std::cout << json_text(report) << std::endl;
  else
    print_plain(report, "");
}

void require_folder_of(const std::string& flag, const std::string& path) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder))
    throw UsageError(flag + " " + path + ": no folder " + folder.string());
}

void require_file_or_nothing_at(const std::string& flag, const std::string& path) {
  const PathKind kind = path_kind(path);
  if (kind == PathKind::nothing || kind == PathKind::regular_file) return;
  const std::string prefix = flag.empty() ? path : flag + " " + path;
  if (kind == PathKind::folder) throw UsageError(prefix + ": a folder has that name");
  throw UsageError(prefix + ": not a regular file (a device or a pipe), so not replaced");
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  require_file_or_nothing_at("", path);
  PartialFile partial(path);
  {
    std::ofstream out(partial.path(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw UsageError("cannot write " + path);
  }
  partial.rename_to_target();
}

}  // namespace mimi
