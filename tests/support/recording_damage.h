// Damage to a recording on disk, seeded: one value of one row edited (as in a SQLite browser),
// or bytes overwritten (a failing disk). For the tests that every reader of a recording reads it
// or refuses it in one line.
#pragma once

#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "support/mutations.h"

namespace mimi::testing {

// Runs sql on the file; the rows it changed (0 when SQLite refused the edit: a NOT NULL, say).
inline int exec_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return 0;
  const bool ok = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK;
  const int changed = ok ? sqlite3_changes(db) : 0;
  sqlite3_close(db);
  return changed;
}

// The first column of each row sql gives, as text.
inline std::vector<std::string> query_column(const std::string& path, const std::string& sql,
                                             int column = 0) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr);
  std::vector<std::string> out;
  while (st && sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(st, column);
    out.emplace_back(text ? reinterpret_cast<const char*>(text) : "");
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

// One value of one row changed to something a person or a bug could leave there.
inline std::string value_edit(const std::string& path, std::mt19937_64& rng) {
  static const std::vector<std::string> tables = {"session", "blocks",        "episodes",
                                                  "steps",   "questionnaire", "events"};
  static const std::vector<std::string> values = {"NULL",
                                                  "-1",
                                                  "0",
                                                  "1e308",
                                                  "-1e308",
                                                  "9223372036854775807",
                                                  "'x'",
                                                  "''",
                                                  "'[]'",
                                                  "'{}'",
                                                  "'[1,2,3]'",
                                                  "'null'",
                                                  "X'00FF'",
                                                  "'[1e999]'",
                                                  "'{\"a\": [1]}'",
                                                  "'[[0.5],[0.5]]'",
                                                  "'running'",
                                                  "'finished'",
                                                  "'B'",
                                                  "'practice'",
                                                  "2",
                                                  "100000"};
  const std::string table = tables[random_index(rng, tables.size())];
  const std::vector<std::string> cols = query_column(path, "PRAGMA table_info(" + table + ")", 1);
  const std::string key = table == "steps" ? "(episode_id, t)" : "rowid";
  const int rows = std::stoi(query_column(path, "SELECT count(*) FROM " + table).at(0));
  if (cols.empty() || rows == 0) return "";
  return "UPDATE " + table + " SET " + cols[random_index(rng, cols.size())] + " = " +
         values[random_index(rng, values.size())] + " WHERE " + key + " = (SELECT " + key +
         " FROM " + table + " LIMIT 1 OFFSET " +
         std::to_string(random_index(rng, static_cast<std::size_t>(rows))) + ")";
}

// Damages the recording at path: a value edit when edit_value, else 48 random bytes past the
// file's header. Returns what was done; changed counts the rows an edit changed.
inline std::string damage_recording(const std::string& path, bool edit_value, std::mt19937_64& rng,
                                    int& changed) {
  if (edit_value) {
    const std::string sql = value_edit(path, rng);
    changed = exec_sql(path, sql);
    return sql;
  }
  const auto size = std::filesystem::file_size(path);
  const auto at = std::uniform_int_distribution<std::uintmax_t>(100, size - 64)(rng);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(static_cast<std::streamoff>(at));
  for (int k = 0; k < 48; ++k) file.put(static_cast<char>(rng()));
  changed = 0;
  return "48 bytes at " + std::to_string(at);
}

}  // namespace mimi::testing
