// Small helpers shared by the subcommands: usage errors and JSON/plain output.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace mimi {

// Bad input named by the user (a flag, a file, a field). main() prints it as one line and exits 2.
// Libraries report bad data with std::invalid_argument, which main() treats the same way.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Prints the report: exactly one JSON object on stdout with --json, else "key: value" lines.
void print_report(const nlohmann::json& report, bool as_json);

// Throws UsageError naming the flag when the folder that path would be written into is missing
// (a typo must not make directories).
void require_folder_of(const std::string& flag, const std::string& path);

// Throws UsageError naming the flag when something other than a regular file has that path: an
// output replaces only a file, never a folder or a device such as /dev/null.
void require_file_or_nothing_at(const std::string& flag, const std::string& path);

// A figure for a plain table: `digits` decimals, "-" when it is undefined (NaN).
std::string fixed(double v, int digits);
// A figure for a JSON report: JSON has no NaN, so an undefined one is null.
nlohmann::json number(double v);

// Writes text to path through a PartialFile and a rename, so no partial file is left behind.
// Refuses a path that holds something other than a regular file.
void write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace mimi
