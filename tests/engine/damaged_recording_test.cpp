// Recordings damaged on disk or by hand (a value edited in a SQLite browser, pages overwritten):
// everything that reads a recording either reads it or refuses it in one line; nothing crashes.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "engine/offline_eval.h"
#include "engine/recorder.h"
#include "engine/recording_export.h"
#include "engine/session_summary.h"
#include "engine/study_session.h"
#include "support/mutations.h"
#include "support/recording_text.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

// A session of practice, 2 phase-A and 2 phase-B blocks of 2 episodes, stopped after
// `episodes` (0: run to the end).
std::string record(const std::filesystem::path& path, int episodes) {
  StudyConfig c = default_study_config("cursor");
  c.practice_episodes = 1;
  c.episodes_per_block = 2;
  c.phase_a_interfaces = 2;
  c.phase_b_interfaces = 2;
  c.n_initial = 1;
  c.estimator_steps = 30;
  c.estimator_seeds = 1;
  c.threads = 1;
  SessionSetup setup;
  setup.config = c;
  setup.seed = 3;
  setup.source = {{"kind", "sim"}, {"profile", "adaptive"}};
  CursorSimSource user("adaptive", 0.0, 3);
  auto session = StudySession::create(path.string(), setup, user);
  StudySession* s = session.get();
  if (episodes > 0)
    session->on_progress = [s, episodes](const SessionProgress& p) {
      if (p.episodes_done >= episodes) s->request_abort();
    };
  session->run();
  return path.string();
}

// Runs sql on the file; the rows it changed (0 when SQLite refused the edit: a NOT NULL, say).
int exec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return 0;
  const bool ok = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK;
  const int changed = ok ? sqlite3_changes(db) : 0;
  sqlite3_close(db);
  return changed;
}

// The first column of each row sql gives, as text.
std::vector<std::string> query(const std::string& path, const std::string& sql, int column = 0) {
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
std::string value_edit(const std::string& path, std::mt19937_64& rng) {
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
  const auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const std::string table = tables[pick(tables.size())];
  const std::vector<std::string> cols = query(path, "PRAGMA table_info(" + table + ")", 1);
  const std::string key = table == "steps" ? "(episode_id, t)" : "rowid";
  const int rows = std::stoi(query(path, "SELECT count(*) FROM " + table).at(0));
  if (cols.empty() || rows == 0) return "";
  return "UPDATE " + table + " SET " + cols[pick(cols.size())] + " = " +
         values[pick(values.size())] + " WHERE " + key + " = (SELECT " + key + " FROM " + table +
         " LIMIT 1 OFFSET " + std::to_string(pick(rows)) + ")";
}

// Everything the app and the CLI read: the tables, the summary, the export, and a resume.
void read_everything(const std::string& path) {
  const Recorder r = Recorder::open(path);
  (void)testing::recording_text(path);
  (void)r.event_records();
  (void)to_json(summarize(r));
  for (const CsvTable& t : export_tables(r)) EXPECT_FALSE(t.text.empty()) << t.file;
  if (r.session().status == "finished") (void)recording_blocks(path);  // what `mimi eval` scores
  if (r.session().status != "finished") {
    CursorSimSource user("adaptive", 0.0, 3);
    auto session = StudySession::resume(path, user);
    StudySession* s = session.get();
    session->on_progress = [s](const SessionProgress&) { s->request_abort(); };
    session->run();
  }
}

TEST(DamagedRecording, EveryReaderReadsItOrRefusesItInOneLine) {
  const auto dir = testing::scratch_dir("damaged_recordings");
  const std::string finished = record(dir / "finished.sqlite", 0);
  const std::string killed = record(dir / "killed.sqlite", 4);
  ASSERT_NO_THROW(read_everything(finished));
  std::mt19937_64 rng(61);
  const std::string copy = (dir / "copy.sqlite").string();
  int taken = 0, refused = 0, edits = 0;
  for (int i = 0; i < 120; ++i) {
    for (const char* leftover : {"", "-wal", "-shm", ".lock"})
      std::filesystem::remove(copy + leftover);
    std::filesystem::copy_file(i % 2 ? killed : finished, copy);
    std::string damage;
    if (i % 4 < 3) {
      damage = value_edit(copy, rng);
      edits += exec(copy, damage);
    } else {  // bytes overwritten somewhere past the file's header
      const auto size = std::filesystem::file_size(copy);
      const auto at = std::uniform_int_distribution<std::uintmax_t>(100, size - 64)(rng);
      std::fstream file(copy, std::ios::in | std::ios::out | std::ios::binary);
      file.seekp(static_cast<std::streamoff>(at));
      for (int k = 0; k < 48; ++k) file.put(static_cast<char>(rng()));
      damage = std::to_string(48) + " bytes at " + std::to_string(at);
    }
    const bool ok = testing::taken_or_refused_in_one_line(
        damage, [&](const std::string&) { read_everything(copy); });
    (ok ? taken : refused) += 1;
  }
  EXPECT_GT(edits, 30);  // most edits took: the damage is real
  EXPECT_GT(taken, 5);
  EXPECT_GT(refused, 5);
}

}  // namespace
}  // namespace mimi
