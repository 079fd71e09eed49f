#include "engine/study_folder.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/recorder.h"
#include "engine/recording_lock.h"
#include "engine/session_notes.h"
#include "engine/study_config.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

namespace fs = std::filesystem;

// A recording of participant p, started at `started` (ISO 8601), left in `status`.
std::string add_recording(const fs::path& dir, const std::string& name, const std::string& task,
                          int participant, const std::string& order, const std::string& status,
                          const std::string& started) {
  const std::string path = (dir / name).string();
  SessionRecord s;
  s.task = task;
  s.config = to_json(default_study_config(task));
  s.participant = participant;
  s.phase_order = order;
  s.source = {{"kind", "device"}, {"device", "mouse"}};
  s.app_version = "test";
  Recorder r = Recorder::create(path, s);
  if (status != "running") r.set_status(status);
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  const std::string sql = "UPDATE session SET started_at = '" + started + "'";
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  return path;
}

void add_episode(const std::string& path) {
  Recorder r = Recorder::open(path);
  BlockRecord b;
  b.phase = "practice";
  b.params = Eigen::VectorXd::Zero(1);
  b.acquisition = "fixed";
  EpisodeRecord e;
  e.block_id = r.add_block(b);
  e.goal = Eigen::Vector2d(1, 0.5);
  e.final_state = Eigen::Vector2d(0.5, 0.5);
  e.started_at = e.ended_at = utc_now();
  r.add_episode(e);
}

TEST(StudyFolder, ASimulatedUsersSessionNamesItsDeviceAsSim) {
  const fs::path dir = testing::scratch_dir("study_folder_sim");
  const std::string path =
      add_recording(dir, "s.sqlite", "cursor", 1, "BA", "finished", "2026-12-01T09:00:00Z");
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  EXPECT_EQ(
      sqlite3_exec(db, R"(UPDATE session SET source = '{"kind": "sim", "profile": "adaptive"}')",
                   nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(db);
  const StudyFolder folder = scan_study_folder(dir.string());
  ASSERT_EQ(folder.sessions.size(), 1u);
  EXPECT_EQ(folder.sessions[0].device, "sim:adaptive");
}

TEST(StudyFolder, ListsEveryRecordingWithItsStateNewestFirst) {
  const fs::path dir = testing::scratch_dir("study_folder_list");
  const std::string finished =
      add_recording(dir, "a.sqlite", "cursor", 1, "BA", "finished", "2026-12-01T09:00:00Z");
  add_recording(dir, "b.sqlite", "cursor", 2, "AB", "aborted", "2026-12-02T09:00:00Z");
  const std::string killed =
      add_recording(dir, "c.sqlite", "cursor", 3, "BA", "running", "2026-12-03T09:00:00Z");
  const std::string live =
      add_recording(dir, "d.sqlite", "lander", 3, "BA", "running", "2026-12-04T09:00:00Z");
  add_episode(killed);
  add_episode(killed);
  Recorder(Recorder::open(finished)).add_event(kNoteEvent, R"({"text": "tired"})");
  std::ofstream(dir / "junk.sqlite") << "not a database at all";
  std::ofstream(dir / "notes.txt") << "ignored";
  fs::create_directories(dir / "old");
  add_recording(dir / "old", "e.sqlite", "cursor", 9, "AB", "finished", "2026-12-05T09:00:00Z");
  const RecordingLock held(live);

  const StudyFolder folder = scan_study_folder(dir.string());
  ASSERT_EQ(folder.sessions.size(), 4u);
  EXPECT_EQ(folder.sessions[0].path, live);
  EXPECT_EQ(folder.sessions[0].state, "running");
  EXPECT_EQ(folder.sessions[0].task, "lander");
  EXPECT_EQ(folder.sessions[1].path, killed);
  EXPECT_EQ(folder.sessions[1].state, "interrupted");
  EXPECT_EQ(folder.sessions[1].summary.episodes, 2);
  EXPECT_EQ(folder.sessions[1].episodes_planned, 10 + 10 * (5 + 30));
  EXPECT_EQ(folder.sessions[2].state, "aborted");
  EXPECT_EQ(folder.sessions[2].participant, 2);
  EXPECT_EQ(folder.sessions[2].order, "AB");
  EXPECT_EQ(folder.sessions[3].state, "finished");
  EXPECT_EQ(folder.sessions[3].notes, 1);
  EXPECT_EQ(folder.sessions[3].device, "mouse");
  EXPECT_FALSE(folder.sessions[3].unfinished());
  EXPECT_TRUE(folder.sessions[1].unfinished());
  ASSERT_EQ(folder.unreadable.size(), 1u);
  EXPECT_EQ(fs::path(folder.unreadable[0].path).filename(), "junk.sqlite");
  EXPECT_NE(folder.unreadable[0].error.find("not a MIMI recording"), std::string::npos);
}

TEST(StudyFolder, TalliesOrdersRepeatedParticipantsAndTheNextFreeId) {
  const fs::path dir = testing::scratch_dir("study_folder_tally");
  add_recording(dir, "a.sqlite", "cursor", 0, "AB", "finished", "2026-12-01T09:00:00Z");
  add_recording(dir, "b.sqlite", "cursor", 1, "BA", "finished", "2026-12-01T10:00:00Z");
  add_recording(dir, "c.sqlite", "cursor", 2, "AB", "finished", "2026-12-01T11:00:00Z");
  add_recording(dir, "d.sqlite", "cursor", 2, "AB", "aborted", "2026-12-01T12:00:00Z");
  add_recording(dir, "e.sqlite", "lander", 6, "AB", "finished", "2026-12-01T13:00:00Z");
  const StudyFolder folder = scan_study_folder(dir.string());
  EXPECT_EQ(finished_orders(folder, "cursor"), (std::map<std::string, int>{{"AB", 2}, {"BA", 1}}));
  EXPECT_EQ(finished_orders(folder, "lander"), (std::map<std::string, int>{{"AB", 1}, {"BA", 0}}));
  EXPECT_EQ(repeated_participants(folder, "cursor"), std::vector<int>{2});
  EXPECT_TRUE(repeated_participants(folder, "lander").empty());
  EXPECT_EQ(next_free_participant(folder, "cursor"), 3);
  EXPECT_EQ(next_free_participant(folder, "lander"), 7);
  const auto two = sessions_of(folder, "cursor", 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].state, "aborted");  // newest first
  EXPECT_TRUE(sessions_of(folder, "lander", 2).empty());
}

// The study's results so far: means over the finished sessions of the task; a figure a session
// lacks (no phase B, too few blocks for a rho) is left out of its mean.
TEST(StudyFolder, FinishedResultsAverageTheFinishedSessionsOfATask) {
  const auto session = [](const std::string& task, const std::string& state, double a, double b,
                          double rho) {
    FolderSession s;
    s.task = task;
    s.state = state;
    s.summary.a_true_reward = a;
    s.summary.b_last50_true_reward = b;
    s.summary.spearman_mi_true = rho;
    return s;
  };
  const double nan = std::nan("");
  StudyFolder folder;
  folder.sessions = {session("cursor", "finished", -0.2, -0.1, 0.5),
                     session("cursor", "finished", -0.4, -0.08, nan),
                     session("cursor", "aborted", -9, -9, -9),
                     session("lander", "finished", 0.1, 0.3, 0.2)};
  const TaskResults cursor = finished_results(folder, "cursor");
  EXPECT_EQ(cursor.sessions, 2);
  EXPECT_DOUBLE_EQ(cursor.a_true_reward, -0.3);
  EXPECT_DOUBLE_EQ(cursor.b_last50_true_reward, -0.09);
  EXPECT_DOUBLE_EQ(cursor.spearman_mi_true, 0.5);
  EXPECT_EQ(finished_results(folder, "lander").sessions, 1);
  const TaskResults none = finished_results(folder, "other");
  EXPECT_EQ(none.sessions, 0);
  EXPECT_TRUE(std::isnan(none.a_true_reward));
}

TEST(StudyFolder, ARescanReadsOnlyTheRecordingsThatChanged) {
  const fs::path dir = testing::scratch_dir("study_folder_rescan");
  const std::string a =
      add_recording(dir, "a.sqlite", "cursor", 1, "AB", "running", "2026-12-01T09:00:00Z");
  add_recording(dir, "b.sqlite", "cursor", 2, "BA", "finished", "2026-12-01T10:00:00Z");
  StudyFolder first = scan_study_folder(dir.string());
  first = scan_study_folder(dir.string(), &first);  // after SQLite's checkpoint at the last close
  ASSERT_EQ(first.sessions.size(), 2u);
  // Marks the copies: a file read again shows its real figures, one taken over keeps the mark.
  for (FolderSession& s : first.sessions) s.notes = 99;
  add_episode(a);
  const StudyFolder second = scan_study_folder(dir.string(), &first);
  ASSERT_EQ(second.sessions.size(), 2u);
  EXPECT_EQ(second.sessions[0].participant, 2);
  EXPECT_EQ(second.sessions[0].notes, 99);  // unchanged: taken over
  EXPECT_EQ(second.sessions[1].notes, 0);   // changed: read again
  EXPECT_EQ(second.sessions[1].summary.episodes, 1);
  EXPECT_EQ(second.sessions[1].state, "interrupted");
  fs::remove(dir / "b.sqlite");
  EXPECT_EQ(scan_study_folder(dir.string(), &second).sessions.size(), 1u);
}

TEST(StudyFolder, AFolderThatIsNotThereIsEmpty) {
  EXPECT_TRUE(scan_study_folder("/nonexistent/mimi/folder").sessions.empty());
  EXPECT_TRUE(scan_study_folder("").sessions.empty());
}

// The setup screen must not say Ready for a data folder that no recording can go into.
TEST(StudyFolder, AFileOrAFolderWithoutAParentCannotHoldRecordings) {
  const fs::path dir = testing::scratch_dir("study_folder_unusable");
  std::ofstream(dir / "notes.txt") << "a file";
  const std::string file = (dir / "notes.txt").string();
  EXPECT_EQ(data_folder_problem(file), "not a folder (a file has that name)");
  EXPECT_EQ(scan_study_folder(file).unusable, "not a folder (a file has that name)");
  EXPECT_EQ(data_folder_problem("/dev/null"), "not a folder (a file has that name)");
  EXPECT_EQ(data_folder_problem((dir / "typo" / "data").string()),
            "no folder " + (dir / "typo").string() + " to make it in");
  EXPECT_EQ(data_folder_problem(file + "/data"), file + " is a file, not a folder");
  EXPECT_EQ(data_folder_problem(dir.string()), "");
  EXPECT_EQ(data_folder_problem((dir / "new").string()), "");  // made for the first recording
  EXPECT_EQ(data_folder_problem("data"), "");                  // in the working folder
}

}  // namespace
}  // namespace mimi
