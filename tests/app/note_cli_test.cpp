// mimi note: the experimenter's notes added to a recording after its session, and listed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/recorder.h"
#include "engine/recording_lock.h"
#include "engine/session_notes.h"
#include "support/recording_damage.h"
#include "support/run_mimi.h"
#include "support/short_session.h"

namespace mimi {
namespace {

using testing::CommandResult;
using testing::expect_refused;
using testing::run_mimi;
using testing::scratch_dir;

TEST(NoteCli, AddsNotesAfterTheSessionAndListsThemAll) {
  const auto dir = scratch_dir("note_cli");
  const std::string rec = testing::simulate_short_session(dir, "s", 3);
  {
    Recorder r = Recorder::open(rec);  // one written during the session, by the dashboard
    r.add_event(kNoteEvent,
                note_detail({utc_now(),
                             "participant sneezed",
                             {{"stage", "episode"}, {"block", 2}, {"episodes_done", 4}}}));
  }
  // One the session could not record before it ended (a full disk), kept beside the recording.
  std::ofstream(unsaved_notes_paths(rec)[0])
      << R"({"time": "2026-12-16T10:00:00.000Z", "text": "kept", "where": {"stage": "episode"}})"
      << "\n";
  const CommandResult added =
      run_mimi("note " + rec + " '  debrief: block 3 felt \"wrong\"  ' --json");
  ASSERT_EQ(added.status, 0) << added.err;
  const nlohmann::json report = nlohmann::json::parse(added.out);
  EXPECT_EQ(report["recovered"], 1);
  EXPECT_FALSE(std::filesystem::exists(unsaved_notes_paths(rec)[0]));
  EXPECT_EQ(report["added"]["text"], "debrief: block 3 felt \"wrong\"");
  EXPECT_EQ(report["added"]["where"]["stage"], "after");
  EXPECT_EQ(report["added"]["where"]["status"], "finished");
  EXPECT_EQ(report["added"]["where"]["episodes_done"], Recorder::open(rec).episode_count());
  ASSERT_EQ(report["notes"].size(), 3u);
  EXPECT_EQ(report["notes"][0]["text"], "participant sneezed");
  EXPECT_EQ(report["notes"][1]["text"], "kept");
  EXPECT_EQ(report["notes"][1]["time"], "2026-12-16T10:00:00.000Z");
  EXPECT_EQ(report["notes"][2], report["added"]);

  // A note of two lines lists its second under its first, indented.
  ASSERT_EQ(run_mimi("note " + rec + " \"$(printf 'two\\nlines')\"").status, 0);
  const CommandResult listed = run_mimi("note " + rec);
  ASSERT_EQ(listed.status, 0) << listed.err;
  EXPECT_EQ(testing::count_lines(listed.out), 5) << listed.out;
  EXPECT_NE(listed.out.find(")  two\n    lines\n"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("(episode, block 2, 4 episodes recorded)  participant sneezed"),
            std::string::npos)
      << listed.out;
  EXPECT_NE(listed.out.find("(after the session)  debrief"), std::string::npos) << listed.out;

  // The export's events table has them, as every event.
  const CommandResult exported = run_mimi("export " + rec + " --out " + (dir / "csv").string());
  ASSERT_EQ(exported.status, 0) << exported.err;
  const std::string events = testing::read_text(dir / "csv" / "events.csv");
  EXPECT_NE(events.find(",note,"), std::string::npos) << events;

  // A session killed and not resumed yet is not over: its note says so.
  const std::string killed = (dir / "killed.sqlite").string();
  std::filesystem::copy_file(rec, killed);
  ASSERT_EQ(testing::exec_sql(killed, "UPDATE session SET status = 'running', ended_at = NULL"), 1);
  const CommandResult between = run_mimi("note " + killed + " 'restarted the PC' --json");
  ASSERT_EQ(between.status, 0) << between.err;
  const nlohmann::json where = nlohmann::json::parse(between.out)["added"]["where"];
  EXPECT_EQ(where["stage"], "interrupted");
  EXPECT_EQ(where["status"], "interrupted");  // as mimi sessions says: nobody is running it
  const CommandResult listed_killed = run_mimi("note " + killed);
  EXPECT_NE(listed_killed.out.find("(while the session was interrupted, " +
                                   std::to_string(Recorder::open(killed).episode_count()) +
                                   " episodes recorded)  restarted the PC"),
            std::string::npos)
      << listed_killed.out;
}

TEST(NoteCli, BadNotesAndRecordingsAreOneLineAndStatusTwo) {
  const auto dir = scratch_dir("note_cli_bad");
  const std::string rec = testing::simulate_short_session(dir, "s", 4);
  const auto events_before = Recorder::open(rec).event_records().size();
  expect_refused(run_mimi("note " + rec + " ''"), "the note is empty");
  expect_refused(run_mimi("note " + rec + " '  \t '"), "the note is empty");
  // Latin-1, not UTF-8 (the shell is sh: printf writes the byte).
  expect_refused(run_mimi("note " + rec + " \"$(printf 'caf\\351')\""), "not UTF-8");
  expect_refused(run_mimi("note " + rec + " \"$(printf 'x\\033[2J')\""), "control character");
  // A C1 control (CSI, U+009B), characters that show nothing, a direction override.
  expect_refused(run_mimi("note " + rec + " \"$(printf 'x\\302\\2332J')\""), "control character");
  expect_refused(run_mimi("note " + rec + " \"$(printf '\\357\\273\\277')\""),
                 "the note is empty (its characters show nothing)");
  expect_refused(run_mimi("note " + rec + " \"$(printf '\\342\\200\\213 \\342\\200\\217')\""),
                 "show nothing");
  expect_refused(run_mimi("note " + rec + " \"$(printf 'a\\342\\200\\256b')\""),
                 "direction override");
  EXPECT_EQ(Recorder::open(rec).event_records().size(), events_before);

  const std::string missing = (dir / "missing.sqlite").string();
  expect_refused(run_mimi("note " + missing + " 'x'"), "does not exist");
  EXPECT_FALSE(std::filesystem::exists(lock_path_for(missing)));
  std::filesystem::create_directory(dir / "folder.sqlite");  // it had said "does not exist"
  expect_refused(run_mimi("note " + (dir / "folder.sqlite").string()), "is a folder");
  std::ofstream(dir / "junk.sqlite") << "not a database";
  expect_refused(run_mimi("note " + (dir / "junk.sqlite").string() + " 'x'"),
                 "damaged or not a MIMI recording");
  expect_refused(run_mimi("note " + (dir / "junk.sqlite").string()),
                 "damaged or not a MIMI recording");
  // A damaged session row is refused when listing, as when adding.
  std::filesystem::copy_file(rec, dir / "status.sqlite");
  ASSERT_EQ(
      testing::exec_sql((dir / "status.sqlite").string(), "UPDATE session SET status = 'weird'"),
      1);
  expect_refused(run_mimi("note " + (dir / "status.sqlite").string()), "damaged");

  // A session that is still running writes its own notes (its dashboard): refused, and nothing
  // is written beside it.
  {
    RecordingLock running(rec);
    expect_refused(run_mimi("note " + rec + " 'x'"), "is in use by a running session");
  }
  EXPECT_EQ(Recorder::open(rec).event_records().size(), events_before);
}

}  // namespace
}  // namespace mimi
