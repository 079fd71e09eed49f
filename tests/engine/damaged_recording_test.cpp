// Recordings damaged on disk or by hand (a value edited in a SQLite browser, pages overwritten):
// everything that reads a recording either reads it or refuses it in one line; nothing crashes.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "engine/offline_eval.h"
#include "engine/recorder.h"
#include "engine/recording_export.h"
#include "engine/session_summary.h"
#include "engine/study_session.h"
#include "support/mutations.h"
#include "support/recording_damage.h"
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
    int changed = 0;
    const std::string damage = testing::damage_recording(copy, i % 4 < 3, rng, changed);
    edits += changed;
    const bool ok = testing::taken_or_refused_in_one_line(
        damage, [&](const std::string&) { read_everything(copy); });
    (ok ? taken : refused) += 1;
  }
  EXPECT_GT(edits, 30);  // most edits took: the damage is real
  EXPECT_GT(taken, 5);
  EXPECT_GT(refused, 5);
}

// Rows deleted or re-pointed by hand, or a table dropped: every reader refuses the file in one
// line that says what is missing (a step deleted inside an episode was scored across the gap).
TEST(DamagedRecording, ARowOrTableTakenAwayIsRefusedBeforeAnythingIsRead) {
  const auto dir = testing::scratch_dir("damaged_structure");
  const std::string finished = record(dir / "finished.sqlite", 0);
  const std::string copy = (dir / "copy.sqlite").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"DELETE FROM steps WHERE episode_id = 3 AND t = 2", "episode 3 of length"},
      {"DELETE FROM steps WHERE episode_id = 3", "has 0 step rows"},
      {"UPDATE steps SET t = 1000 WHERE episode_id = 3 AND t = 1", "has no step 1"},
      {"UPDATE episodes SET block_id = 999 WHERE id = 3",
       "a row of its episodes table refers to a row of blocks that is not there"},
      {"UPDATE steps SET episode_id = 999 WHERE episode_id = 3 AND t = 0",
       "a row of its steps table refers to a row of episodes that is not there"},
      {"DROP TABLE questionnaire", "it has no questionnaire table"}};
  for (const auto& [sql, why] : cases) {
    for (const char* leftover : {"", "-wal", "-shm"}) std::filesystem::remove(copy + leftover);
    std::filesystem::copy_file(finished, copy);
    ASSERT_GE(testing::exec_sql(copy, sql), sql.starts_with("DROP") ? 0 : 1) << sql;
    try {
      read_everything(copy);
      ADD_FAILURE() << "read: " << sql;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << sql << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
}

// Damage a resume cannot go on from is refused in one line before anything is recorded: the
// user's state after the last episode, an episode missing inside a block (the next would take a
// number in use), a session config of another task.
TEST(DamagedRecording, AResumeRefusesWhatItCannotGoOnFrom) {
  const auto dir = testing::scratch_dir("damaged_resume");
  const std::string killed = record(dir / "killed.sqlite", 4);
  const std::string copy = (dir / "copy.sqlite").string();
  for (const std::string sql :
       {"UPDATE episodes SET source_state = NULL WHERE id = (SELECT max(id) FROM episodes)",
        "UPDATE episodes SET source_state = '{\"belief\": \"x\"}' WHERE id = "
        "(SELECT max(id) FROM episodes)",
        "DELETE FROM episodes WHERE block_id = 2 AND idx = 0",
        "UPDATE session SET config = '{\"task\": \"lander\"}'"}) {
    for (const char* leftover : {"", "-wal", "-shm"}) std::filesystem::remove(copy + leftover);
    std::filesystem::copy_file(killed, copy);
    ASSERT_EQ(testing::exec_sql(copy, sql), 1) << sql;
    const auto episodes = [&] {
      return testing::query_column(copy, "SELECT count(*) FROM episodes");
    };
    const auto before = episodes();
    try {
      CursorSimSource user("adaptive", 0.0, 3);
      StudySession::resume(copy, user)->run();
      ADD_FAILURE() << "resumed: " << sql;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("is damaged"), std::string::npos) << e.what();
    }
    EXPECT_EQ(episodes(), before) << sql;  // nothing added
  }
}

}  // namespace
}  // namespace mimi
