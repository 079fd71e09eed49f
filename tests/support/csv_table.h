// Reading back a CSV file the way pandas or R would: a header, then rows, RFC 4180 quoting
// (quoted cells may hold commas, doubled quotes and line breaks).
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/run_mimi.h"

namespace mimi::testing {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::out_of_range("no column " + name);
  }
  const std::string& at(std::size_t row, const std::string& name) const {
    return rows.at(row).at(column(name));
  }
  bool has(const std::string& name) const {
    for (const auto& h : header)
      if (h == name) return true;
    return false;
  }
};

inline CsvTable parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> records(1, std::vector<std::string>(1));
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    auto& cell = records.back().back();
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      records.back().emplace_back();
    } else if (c == '\n') {
      records.emplace_back(1);
    } else {
      cell += c;
    }
  }
  if (records.back().size() == 1 && records.back()[0].empty()) records.pop_back();  // last newline
  CsvTable t;
  if (records.empty()) return t;
  t.header = records[0];
  t.rows.assign(records.begin() + 1, records.end());
  for (const auto& r : t.rows)
    if (r.size() != t.header.size()) throw std::runtime_error("ragged CSV row");
  return t;
}

inline CsvTable read_csv(const std::filesystem::path& path) {
  return parse_csv(read_text(path));
}

}  // namespace mimi::testing
