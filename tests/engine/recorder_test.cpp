#include "engine/recorder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "support/recording_text.h"
#include "support/run_mimi.h"
#include "support/small_disk.h"

namespace mimi {
namespace {

SessionRecord session_record() {
  SessionRecord s;
  s.task = "cursor";
  s.config = {{"task", "cursor"}};
  s.seed = 12345678901234ull;
  s.participant = 7;
  s.phase_order = "BA";
  s.source = {{"kind", "sim"}};
  s.app_version = "test";
  return s;
}

// A block of the cursor task: its interface has one parameter.
BlockRecord cursor_block() {
  BlockRecord b;
  b.phase = "practice";
  b.params = Eigen::VectorXd::Constant(1, 0.5);
  return b;
}

EpisodeRecord episode(int block_id, int index) {
  EpisodeRecord e;
  e.block_id = block_id;
  e.index = index;
  e.seed = 42;
  e.goal = Eigen::Vector2d(0.1, 0.9);
  e.success = true;
  e.true_reward = -0.0768666;
  e.length = 2;
  e.final_state = Eigen::Vector2d(1.0 / 3.0, 0.5);
  e.source_state = {{"belief", 0.25}};
  e.started_at = e.ended_at = utc_now();
  for (int t = 0; t < 2; ++t)
    e.steps.push_back({t,
                       1.5 + t,
                       Eigen::Vector2d(0.5, 0.5 + 0.02 * t),
                       Eigen::Vector2d(0.6, 0.8),
                       Eigen::Vector2d(-0.8, 0.6),
                       {}});
  return e;
}

TEST(Recorder, RoundTripsEverything) {
  const auto dir = testing::scratch_dir("recorder_roundtrip");
  const std::string path = (dir / "r.sqlite").string();
  {
    Recorder r = Recorder::create(path, session_record());
    BlockRecord b;
    b.phase = "B";
    b.phase_index = 2;
    b.params = Eigen::VectorXd::Constant(1, 2.0 / 3.0);
    b.acquisition = "ei";
    b.predicted_mean = 0.5;
    b.optimizer_state = {{"observations", 3}};
    const int id = r.add_block(b);
    r.add_episode(episode(id, 0));
    r.set_block_score(id, 1.25, 0.125, -0.08, 0.01);
    r.add_questionnaire({"B",
                         {7, 6, 5, 4},
                         "straight lines",
                         {"Ich hatte die Kontrolle", "b", "c", "d", "Ihre Strategie?"}});
    r.add_event("pause", "by the experimenter");
  }
  const Recorder r = Recorder::open(path);
  const SessionRecord s = r.session();
  EXPECT_EQ(s.seed, 12345678901234ull);
  EXPECT_EQ(s.participant, 7);
  EXPECT_EQ(s.phase_order, "BA");
  EXPECT_EQ(s.status, "running");
  const auto blocks = r.blocks();
  ASSERT_EQ(blocks.size(), 1u);
  EXPECT_EQ(blocks[0].params[0], 2.0 / 3.0);  // exact
  EXPECT_EQ(*blocks[0].mi, 1.25);
  EXPECT_EQ(*blocks[0].predicted_mean, 0.5);
  EXPECT_FALSE(blocks[0].predicted_std.has_value());
  EXPECT_EQ(blocks[0].optimizer_state["observations"], 3);
  const auto episodes = r.episodes(blocks[0].id, true);
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].final_state[0], 1.0 / 3.0);
  EXPECT_EQ(episodes[0].source_state["belief"], 0.25);
  ASSERT_EQ(episodes[0].steps.size(), 2u);
  EXPECT_EQ(episodes[0].steps[1].state[1], 0.5 + 0.02);
  EXPECT_TRUE(r.episodes(blocks[0].id, false)[0].steps.empty());
  const EpisodeRecord one = r.episode(episodes[0].id, true);  // by its id alone
  EXPECT_EQ(one.block_id, blocks[0].id);
  EXPECT_EQ(one.steps.size(), 2u);
  EXPECT_THROW(r.episode(episodes[0].id + 1, false), std::invalid_argument);
  ASSERT_EQ(r.questionnaires().size(), 1u);
  EXPECT_EQ(r.questionnaires()[0].likert, (std::vector<int>{7, 6, 5, 4}));
  EXPECT_EQ(r.questionnaires()[0].text, "straight lines");
  EXPECT_EQ(
      r.questionnaires()[0].questions,  // as the participant read them
      (std::vector<std::string>{"Ich hatte die Kontrolle", "b", "c", "d", "Ihre Strategie?"}));
  EXPECT_EQ(r.events().back().first, "pause");
}

TEST(Recorder, UsesWal) {
  const auto dir = testing::scratch_dir("recorder_wal");
  const std::string path = (dir / "r.sqlite").string();
  Recorder r = Recorder::create(path, session_record());
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_stmt* q = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &q, nullptr);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(q, 0)), "wal");
  sqlite3_finalize(q);
  sqlite3_close(db);
}

// A byte flipped inside a stored value passes SQLite's checks: reading it back is a clear error
// naming the recording and the column, without the damaged bytes.
TEST(Recorder, ADamagedStoredValueIsAClearErrorNamingItsColumn) {
  const auto dir = testing::scratch_dir("recorder_damaged_value");
  const std::string path = (dir / "r.sqlite").string();
  {
    Recorder r = Recorder::create(path, session_record());
    EpisodeRecord e = episode(0, 0);
    e.block_id = r.add_block(cursor_block());
    r.add_episode(e);
  }
  const auto damage = [&](const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  };
  const auto error_of = [&](const std::function<void(const Recorder&)>& read) {
    try {
      read(Recorder::open(path));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  damage("UPDATE steps SET command = '[0.5, 0' || char(2) || ']' WHERE t = 1");
  std::string why = error_of([](const Recorder& r) { r.episodes(r.blocks().at(0).id, true); });
  EXPECT_EQ(why, "recording " + path + " is damaged: its steps.command is not valid JSON");
  EXPECT_NO_THROW(Recorder::open(path).episodes(1, false));  // the rest still reads

  damage("UPDATE blocks SET params = '{\"a\": 1}'");
  why = error_of([](const Recorder& r) { r.blocks(); });
  EXPECT_EQ(why, "recording " + path + " is damaged: its blocks.params is not a list of numbers");

  // Values of the right kind but the wrong size or type: readers index vectors by the task's
  // sizes, and SQLite would read text where a number was as 0.
  damage("UPDATE blocks SET params = '[0.5]'");
  damage("UPDATE steps SET state = '[0.5, 0.5, 0.5]' WHERE t = 1");
  why = error_of([](const Recorder& r) { r.episodes(r.blocks().at(0).id, true); });
  EXPECT_EQ(why, "recording " + path +
                     " is damaged: its steps.state holds 3 numbers where its task has 2");
  damage("UPDATE steps SET state = '[0.5, 0.5]', command = '[0.6, 0.8]'");
  damage("UPDATE episodes SET true_reward = 'x'");
  why = error_of([](const Recorder& r) { r.episodes(r.blocks().at(0).id, false); });
  EXPECT_EQ(why,
            "recording " + path + " is damaged: its episodes.true_reward is not a finite number");
  damage("UPDATE episodes SET true_reward = 1e999");
  EXPECT_NE(error_of([](const Recorder& r) { r.episodes(r.blocks().at(0).id, false); }),
            "no error");
  damage("UPDATE episodes SET true_reward = -0.1, length = 2.5");
  why = error_of([](const Recorder& r) { r.episodes(r.blocks().at(0).id, false); });
  EXPECT_EQ(why, "recording " + path + " is damaged: its episodes.length is not a whole number");
  damage("UPDATE episodes SET length = 2; UPDATE blocks SET phase = 'C'");
  why = error_of([](const Recorder& r) { r.blocks(); });
  EXPECT_EQ(why, "recording " + path + " is damaged: its blocks.phase is not practice, A or B");
  damage("UPDATE blocks SET phase = 'practice'; UPDATE session SET task = 'darts'");
  EXPECT_EQ(error_of([](const Recorder&) {}),
            "recording " + path + " is damaged: its session.task is not a task of this mimi " +
                "(cursor, lander)");
  damage("UPDATE session SET task = 'cursor'");
  EXPECT_NO_THROW(testing::recording_text(path));  // every repair took

  damage("UPDATE session SET config = '{\"task\": \"cur'");
  why = error_of([](const Recorder& r) { r.session(); });
  EXPECT_EQ(why, "recording " + path + " is damaged: its session.config is not valid JSON");

  // SQLite quotes the damaged bytes of a schema it cannot parse; the message does not.
  damage(
      "PRAGMA writable_schema=ON; UPDATE sqlite_master SET sql = 'CREATE TABLE events(' || "
      "char(2) || ')' WHERE name = 'events'");
  why = error_of([](const Recorder&) {});
  EXPECT_NE(why.find("is damaged or not a MIMI recording"), std::string::npos) << "[" << why << "]";
  EXPECT_EQ(why.find('\x02'), std::string::npos) << why;
}

TEST(Recorder, ALeftoverOfAKilledCreationIsReplaced) {
  const auto dir = testing::scratch_dir("recorder_leftover");
  const std::string path = (dir / "r.sqlite").string();
  std::ofstream(path + ".creating") << "half a database";
  Recorder::create(path, session_record());
  EXPECT_FALSE(std::filesystem::exists(path + ".creating"));
  EXPECT_EQ(Recorder::open(path).session().participant, 7);
}

// A recording deleted without its WAL leaves pages of its own there, which SQLite would read into
// a new recording of that name: that is refused, naming the file, and the WAL is kept.
TEST(Recorder, AWalLeftByADeletedRecordingIsRefusedAndKept) {
  const auto dir = testing::scratch_dir("recorder_orphan_wal");
  const std::string old_path = (dir / "old.sqlite").string(), path = (dir / "r.sqlite").string();
  {
    Recorder old = Recorder::create(old_path, session_record());
    EpisodeRecord e = episode(0, 0);
    e.block_id = old.add_block(cursor_block());
    old.add_episode(e);
    std::filesystem::copy_file(old_path + "-wal",
                               path + "-wal");  // its pages, not yet checkpointed
  }
  try {
    Recorder::create(path, session_record());
    ADD_FAILURE() << "a recording was made over a WAL left by another";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(path + "-wal"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::exists(path + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(path));
  // Once it is moved away, the name records afresh.
  std::filesystem::rename(path + "-wal", (dir / "kept-wal").string());
  Recorder::create(path, session_record());
  EXPECT_EQ(Recorder::open(path).episode_count(), 0);
}

// Reading the recording of a killed session leaves its files as they were: its last episodes
// stay in the WAL beside it (closing a connection would fold them into the file and delete it).
TEST(Recorder, ReadingARecordingLeftByAKilledSessionChangesNoFile) {
  const auto dir = testing::scratch_dir("recorder_read_killed");
  const std::string live = (dir / "live.sqlite").string(), path = (dir / "r.sqlite").string();
  const auto bytes = [](const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  Recorder writer = Recorder::create(live, session_record());
  EpisodeRecord e = episode(0, 0);
  e.block_id = writer.add_block(cursor_block());
  writer.add_episode(e);
  // The files as a SIGKILL leaves them: the episode committed in the WAL only.
  for (const char* suffix : {"", "-wal"}) std::filesystem::copy_file(live + suffix, path + suffix);
  const std::string file = bytes(path), wal = bytes(path + "-wal");
  ASSERT_FALSE(wal.empty());
  EXPECT_EQ(Recorder::open_to_read(path).episode_count(), 1);
  EXPECT_EQ(bytes(path), file);
  EXPECT_EQ(bytes(path + "-wal"), wal);
  // Opened to write (a resume), the episode is folded into the file on closing, as before.
  EXPECT_EQ(Recorder::open(path).episode_count(), 1);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
  EXPECT_EQ(Recorder::open_to_read(path).episode_count(), 1);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal")) << "a reader leaves no WAL of its own";
}

TEST(Recorder, RefusesToOverwrite) {
  const auto dir = testing::scratch_dir("recorder_exists");
  const std::string path = (dir / "r.sqlite").string();
  Recorder::create(path, session_record());
  EXPECT_THROW(Recorder::create(path, session_record()), std::invalid_argument);
}

TEST(Recorder, DeviceReadingsRoundTripAndVersionOneFilesAreUpgraded) {
  const auto dir = testing::scratch_dir("recorder_device");
  const std::string path = (dir / "r.sqlite").string();
  EpisodeRecord e = episode(0, 0);
  e.steps[1].device = {{"hand", true}, {"landmarks", {1.5, 2.25, -0.5}}};
  {
    Recorder r = Recorder::create(path, session_record());
    e.block_id = r.add_block(cursor_block());
    r.add_episode(e);
  }
  {
    const Recorder r = Recorder::open(path);
    const auto steps = r.episodes(e.block_id, true).at(0).steps;
    EXPECT_TRUE(steps[0].device.is_null());
    EXPECT_EQ(steps[1].device, e.steps[1].device);
  }
  // The same file as version 1 wrote it: no device column.
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  ASSERT_EQ(sqlite3_exec(db, "ALTER TABLE steps DROP COLUMN device; PRAGMA user_version = 1",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  Recorder r = Recorder::open(path);
  const auto old_steps = r.episodes(e.block_id, true).at(0).steps;
  ASSERT_EQ(old_steps.size(), 2u);
  EXPECT_TRUE(old_steps[1].device.is_null());
  EpisodeRecord next = e;
  next.index = 1;
  r.add_episode(next);  // the upgraded file takes readings again
  EXPECT_EQ(r.episodes(e.block_id, true).at(1).steps[1].device, e.steps[1].device);
}

TEST(Recorder, MissingDamagedAndNewerFilesAreClearErrors) {
  const auto dir = testing::scratch_dir("recorder_bad");
  EXPECT_THROW(Recorder::open((dir / "none.sqlite").string()), std::invalid_argument);

  const std::string garbage = (dir / "garbage.sqlite").string();
  std::ofstream(garbage) << std::string(5000, 'x');
  EXPECT_THROW(Recorder::open(garbage), std::invalid_argument);

  const std::string newer = (dir / "newer.sqlite").string();
  Recorder::create(newer, session_record());
  sqlite3* db = nullptr;
  sqlite3_open(newer.c_str(), &db);
  sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  try {
    Recorder::open(newer);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99"), std::string::npos);
  }

  // A valid SQLite file that is not a recording.
  const std::string other = (dir / "other.sqlite").string();
  sqlite3_open(other.c_str(), &db);
  sqlite3_exec(db, "CREATE TABLE t(x)", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  EXPECT_THROW(Recorder::open(other), std::invalid_argument);

  // A recording whose pages were overwritten: SQLite lists many problems, the error keeps one line.
  const std::string broken = (dir / "broken.sqlite").string();
  Recorder::create(broken, session_record());
  sqlite3_open(broken.c_str(), &db);
  sqlite3_exec(db,
               "PRAGMA journal_mode=DELETE; CREATE TABLE pad(x); WITH RECURSIVE n(i) AS (SELECT 1 "
               "UNION ALL SELECT i + 1 FROM n WHERE i < 400) INSERT INTO pad SELECT "
               "randomblob(300) FROM n; CREATE INDEX pad_x ON pad(x);",
               nullptr, nullptr, nullptr);
  sqlite3_close(db);
  const auto size = std::filesystem::file_size(broken);
  {
    std::fstream file(broken, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>(size * 3 / 4));
    for (int i = 0; i < 2000; ++i) file.put(static_cast<char>(0xde + i % 3));
  }
  try {
    Recorder::open(broken);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("is damaged"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Recorder, FailedEpisodeLeavesNothingBehind) {
  const auto dir = testing::scratch_dir("recorder_atomic");
  const std::string path = (dir / "r.sqlite").string();
  Recorder r = Recorder::create(path, session_record());
  BlockRecord b;
  b.phase = "A";
  b.params = Eigen::VectorXd::Zero(1);
  b.acquisition = "random";
  const int id = r.add_block(b);
  r.add_episode(episode(id, 0));
  EXPECT_ANY_THROW(r.add_episode(episode(id, 0)));  // same index twice: the transaction rolls back
  EXPECT_EQ(r.episodes(id, true).size(), 1u);
  EXPECT_EQ(r.episodes(id, true)[0].steps.size(), 2u);
  r.add_episode(episode(id, 1));  // and the recorder still works
  EXPECT_EQ(r.episodes(id, false).size(), 2u);
}

// A recording on storage that cannot be written (a read-only share): SQLite can make no -shm
// index there, which a WAL file needs, and reading it failed as "damaged".
TEST(Recorder, ARecordingOnReadOnlyStorageIsReadAsItIs) {
  const auto dir = testing::small_disk_scratch_dir("recorder_read_only");
  const testing::SmallDisk disk(dir / "small", "2m");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  const std::string path = (disk.dir / "a b?#%.sqlite").string();  // also a name to escape
  {
    Recorder writer = Recorder::create(path, session_record());
    EpisodeRecord e = episode(0, 0);
    e.block_id = writer.add_block(cursor_block());
    writer.add_episode(e);
  }
  ASSERT_FALSE(std::filesystem::exists(path + "-wal"));  // merged on closing
  ASSERT_TRUE(testing::SmallDisk::shell("mount -o remount,ro " + disk.dir.string()));
  const Recorder r = Recorder::open_to_read(path);
  EXPECT_EQ(r.episode_count(), 1);
  EXPECT_EQ(r.session().participant, session_record().participant);
  // A WAL beside it could not be read there: the error says what to do.
  ASSERT_TRUE(testing::SmallDisk::shell("mount -o remount,rw " + disk.dir.string()));
  std::ofstream(path + "-wal") << "pages";
  ASSERT_TRUE(testing::SmallDisk::shell("mount -o remount,ro " + disk.dir.string()));
  try {
    Recorder::open_to_read(path);
    FAIL() << "read without its WAL";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("copy the two to a writable folder"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(Recorder::open(path), std::invalid_argument);  // to write: refused as before
  ASSERT_TRUE(testing::SmallDisk::shell("mount -o remount,rw " + disk.dir.string()));
}

}  // namespace
}  // namespace mimi
