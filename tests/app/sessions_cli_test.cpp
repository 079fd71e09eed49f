// mimi sessions: a data folder's recordings, the orders' balance and the IDs used twice.
#include <gtest/gtest.h>
#include <spdlog/fmt/fmt.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/run_mimi.h"
#include "support/short_session.h"

namespace mimi {
namespace {

using testing::CommandResult;
using testing::expect_refused;
using testing::run_mimi;
using testing::scratch_dir;
using testing::simulate_short_session;

// A copy of a recording as another participant's session, started later (one simulated session
// is enough to fill a folder).
void copy_as(const std::string& from, const std::filesystem::path& to, int participant,
             const std::string& order, const std::string& started_at) {
  std::filesystem::copy_file(from, to);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(to.c_str(), &db), SQLITE_OK);
  const std::string sql = "UPDATE session SET participant = " + std::to_string(participant) +
                          ", phase_order = '" + order + "', started_at = '" + started_at + "'";
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

TEST(SessionsCli, ListsTheFolderAndTalliesItsTasks) {
  const auto dir = scratch_dir("sessions_cli");
  const std::string p0 = simulate_short_session(dir, "p0", 1, "--participant 0");
  copy_as(p0, dir / "p1.sqlite", 1, "BA", "2999-01-01T00:00:00.000Z");
  copy_as(p0, dir / "p1_again.sqlite", 1, "BA", "2999-01-02T00:00:00.000Z");
  ASSERT_EQ(run_mimi("note " + p0 + " 'asked for a break'").status, 0);
  std::ofstream(dir / "broken.sqlite") << "not a database";

  const CommandResult r = run_mimi("sessions " + dir.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  ASSERT_EQ(report["sessions"].size(), 3u);
  EXPECT_EQ(report["sessions"][0]["participant"], 1);  // newest first
  const nlohmann::json& first = report["sessions"][2];
  EXPECT_EQ(first["file"], p0);
  EXPECT_EQ(first["state"], "finished");
  EXPECT_EQ(first["notes"], 1);
  EXPECT_EQ(first["order"], "AB");
  EXPECT_EQ(first["episodes"], first["episodes_planned"]);
  EXPECT_EQ(report["sessions"][1]["state"], "finished");
  EXPECT_EQ(report["sessions"][1]["order"], "BA");
  const nlohmann::json& cursor = report["tasks"]["cursor"];
  EXPECT_EQ(cursor["sessions"], 3);
  EXPECT_EQ(cursor["finished"], 3);
  EXPECT_EQ(cursor["finished_orders"]["AB"], 1);
  EXPECT_EQ(cursor["finished_orders"]["BA"], 2);
  EXPECT_EQ(cursor["repeated_participants"], nlohmann::json::array({1}));
  EXPECT_EQ(cursor["next_participant"], 2);
  // Each session's results, and their means over the finished ones (here three copies of one).
  const nlohmann::json& phases = first["summary"]["phases"];
  const double a_reward = phases["A"]["true_reward"], b_reward = phases["B"]["last50_true_reward"];
  EXPECT_LT(a_reward, 0.0);
  EXPECT_GT(a_reward, -1.0);
  EXPECT_EQ(first["summary"]["blocks"], 5);  // A 2, B 3
  const nlohmann::json& results = cursor["finished_results"];
  EXPECT_NEAR(results["a_true_reward"].get<double>(), a_reward, 1e-12);
  EXPECT_NEAR(results["b_last50_true_reward"].get<double>(), b_reward, 1e-12);
  EXPECT_NEAR(results["spearman_mi_true"].get<double>(),
              first["summary"]["spearman_mi_true"].get<double>(), 1e-12);
  ASSERT_EQ(report["unreadable"].size(), 1u);
  EXPECT_NE(report["unreadable"][0]["error"].get<std::string>().find("not a MIMI recording"),
            std::string::npos);

  const CommandResult plain = run_mimi("sessions " + dir.string());
  ASSERT_EQ(plain.status, 0) << plain.err;
  // The head, the rows, the task's two lines, the bad file.
  EXPECT_EQ(testing::count_lines(plain.out), 1 + 3 + 2 + 1) << plain.out;
  EXPECT_NE(plain.out.find("cursor: 3 finished (AB 1, BA 2), 0 unfinished; next unused "
                           "participant ID 2; participant 1 has 2 sessions"),
            std::string::npos)
      << plain.out;
  const std::string a_text = fmt::format("{:.4f}", a_reward);
  EXPECT_NE(plain.out.find("over the 3 finished: phase A reward " + a_text +
                           ", phase B last 50 "
                           "episodes " +
                           fmt::format("{:.4f}", b_reward)),
            std::string::npos)
      << plain.out;
  EXPECT_NE(plain.out.find("not a readable recording: broken.sqlite"), std::string::npos);
}

TEST(SessionsCli, AnEmptyFolderSaysSoAndAMissingOneIsRefused) {
  const auto dir = scratch_dir("sessions_cli_bad");
  const CommandResult empty = run_mimi("sessions " + dir.string() + " --json");
  ASSERT_EQ(empty.status, 0) << empty.err;
  EXPECT_TRUE(nlohmann::json::parse(empty.out)["sessions"].empty());
  EXPECT_NE(run_mimi("sessions " + dir.string()).out.find("no recordings"), std::string::npos);
  expect_refused(run_mimi("sessions " + (dir / "missing").string()), "does not exist");
  std::ofstream(dir / "file.txt") << "x";
  expect_refused(run_mimi("sessions " + (dir / "file.txt").string()), "is not a folder");
  expect_refused(run_mimi("sessions"), "folder is required");
  expect_refused(run_mimi("sessions ''"), "an empty path");
}

// A file name with a line break or an escape sequence would break the table's row, or act on
// the terminal: it shows as '?' there.
TEST(SessionsCli, AFileNameIsShownWithoutWhatWouldActOnTheTerminal) {
  const auto dir = scratch_dir("sessions_cli_names");
  const std::string rec = testing::simulate_short_session(dir, "s", 2);
  std::filesystem::rename(rec, dir / "a\nb\x1b[31mred.sqlite");
  const CommandResult listed = run_mimi("sessions " + dir.string());
  ASSERT_EQ(listed.status, 0) << listed.err;
  EXPECT_NE(listed.out.find("a?b?[31mred.sqlite"), std::string::npos) << listed.out;
  EXPECT_EQ(listed.out.find('\x1b'), std::string::npos);
}

}  // namespace
}  // namespace mimi
