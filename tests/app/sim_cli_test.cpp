// mimi sim end to end: a short session, refusals, bad configs, and SIGKILL at random moments.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "engine/study_session.h"
#include "support/recording_text.h"
#include "support/run_mimi.h"
#include "support/small_disk.h"

namespace mimi {
namespace {

using testing::count_lines;
using testing::run_mimi;

std::string write_short_config(const std::filesystem::path& dir) {
  const auto path = dir / "short.json";
  std::ofstream(path) << R"({"task": "cursor", "practice_episodes": 2, "episodes_per_block": 3,
    "phase_a_interfaces": 2, "phase_b_interfaces": 4, "n_initial": 2, "estimator_steps": 80,
    "estimator_seeds": 1, "threads": 1})";
  return path.string();
}

TEST(SimCli, ShortSessionPrintsTheSummary) {
  const auto dir = testing::scratch_dir("sim_short");
  const std::string out = (dir / "s.sqlite").string();
  const auto r =
      run_mimi("sim --config " + write_short_config(dir) + " --seed 3 --out " + out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 1);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"task", "user", "order", "blocks", "episodes", "seconds", "final_params",
                          "best_params", "phases", "spearman_mi_true", "reward_split_half"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["blocks"], 6);
  EXPECT_EQ(j["episodes"], 20);
  EXPECT_EQ(j["user"], "adaptive");
  EXPECT_TRUE(j["phases"]["B"].contains("last50_true_reward"));
  EXPECT_TRUE(std::filesystem::exists(dir / "s.log"));
  EXPECT_NE(testing::read_text(dir / "s.log").find("block 2"), std::string::npos);
}

// Blocks of one oracle episode are too short to score: the session still ends, exit 0, with the
// rewards of every block and no MI (it stopped at the first block, exit 2).
TEST(SimCli, BlocksTooShortToScoreLeaveTheMiFiguresEmpty) {
  const auto dir = testing::scratch_dir("sim_unscored");
  const auto config = dir / "one_episode.json";
  std::ofstream(config) << R"({"task": "cursor", "practice_episodes": 0, "episodes_per_block": 1,
    "phase_a_interfaces": 2, "phase_b_interfaces": 3, "n_initial": 2, "threads": 1})";
  const auto r = run_mimi("sim --config " + config.string() + " --user oracle --out " +
                          (dir / "s.sqlite").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["blocks"], 5);
  EXPECT_EQ(j["episodes"], 5);
  EXPECT_TRUE(j["spearman_mi_true"].is_null());
  EXPECT_TRUE(j["phases"]["B"]["mi"].is_null());
  EXPECT_NEAR(j["phases"]["B"]["true_reward"].get<double>(), -0.0769, 1e-3);
  EXPECT_EQ(j["final_params"].size(), 1u);
  EXPECT_NE(r.err.find("has no score (too few samples"), std::string::npos) << r.err;
}

TEST(SimCli, RefusesToOverwriteUnlessForced) {
  const auto dir = testing::scratch_dir("sim_overwrite");
  const std::string config = write_short_config(dir), out = (dir / "s.sqlite").string();
  ASSERT_EQ(run_mimi("sim --config " + config + " --out " + out).status, 0);
  const std::string before = testing::recording_text(out);
  auto r = run_mimi("sim --config " + config + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_EQ(testing::recording_text(out), before);
  r = run_mimi("sim --config " + config + " --out " + out + " --resume");  // already finished
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(testing::recording_text(out), before);
  EXPECT_EQ(run_mimi("sim --config " + config + " --seed 9 --out " + out + " --force").status, 0);
  EXPECT_NE(testing::recording_text(out), before);
}

// A recording deleted without its WAL: a new one of its name is refused (the WAL is kept and
// nothing is written) until --force replaces the leftovers too.
TEST(SimCli, AWalLeftByADeletedRecordingIsRefusedUnlessForced) {
  const auto dir = testing::scratch_dir("sim_orphan_wal");
  const std::string config = write_short_config(dir), out = (dir / "s.sqlite").string();
  std::ofstream(out + "-wal") << "pages of a recording deleted without its WAL";
  auto r = run_mimi("sim --config " + config + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(out + "-wal"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir / "s.log"));
  r = run_mimi("sim --config " + config + " --out " + out + " --force");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Recorder::open(out).episode_count(), 20);
}

TEST(SimCli, BadInputIsOneLineAndExit2) {
  const auto dir = testing::scratch_dir("sim_bad");
  std::ofstream(dir / "typo.json") << R"({"phase_b_interfaces": 3, "episodes_per_blok": 4})";
  std::ofstream(dir / "garbage.sqlite") << "not a database at all, just text";
  std::ofstream(dir / "texts.json") << R"({"likert_1": "Ich hatte die Kontrolle"})";
  std::ofstream(dir / "translated.json") << R"({"participant_texts": "texts.json"})";
  std::ofstream(dir / "degrees.json") << R"({"practice_params": [90]})";
  std::filesystem::create_directory(dir / "folder");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  const std::string out = " --out " + (dir / "s.sqlite").string();
  struct Case {
    std::string args, mentions;
  };
  for (const Case& c :
       {Case{"sim --config " + (dir / "typo.json").string() + out, "episodes_per_blok"},
        Case{"sim --config " + (dir / "none.json").string() + out, "none.json"},
        Case{"sim --config " + (dir / "translated.json").string() + out,
             "texts.json: no text for 'answer_all'"},
        Case{"sim --user wizard" + out, "wizard"},
        Case{"sim --task lander --user adaptive" + out, "adaptive"},
        Case{"sim --participant 2 --order BA" + out, "order"},
        Case{"sim --resume --out " + (dir / "garbage.sqlite").string(), "garbage.sqlite"},
        Case{"sim --out " + (dir / "no_such_folder" / "s.sqlite").string(), "no folder"},
        Case{"sim", "--out"},
        // Empty values were taken as the defaults: the paper's protocol, the adaptive user.
        Case{"sim --config ''" + out, "--config: an empty value"},
        Case{"sim --user ''" + out, "--user: an empty value"}, Case{"sim --out ''", "--out"},
        Case{"sim --participant 0x10" + out, "--participant: 0x10 is not a whole number"},
        Case{"sim --config " + (dir / "degrees.json").string() + out,
             "practice_params: theta = 90 is outside [0, 6.28319)"},
        // Only a file is ever replaced: --force on a folder or a device is refused.
        Case{"sim --force --out " + (dir / "folder").string(), "a folder has that name"},
        Case{"sim --out " + (dir / "folder").string(), "a folder has that name"},
        Case{"sim --force --out " + (dir / "fifo").string(), "not a regular file"},
        Case{"sim --task lander --user-intuitive-angle 1" + out, "is for the cursor task"},
        // Continue it or replace it: not both.
        Case{"sim --resume --force" + out, "--resume excludes --force"}}) {
    const auto r = run_mimi(c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(count_lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "s.sqlite"));
  EXPECT_FALSE(std::filesystem::exists(dir / "s.log"));  // nor the log beside it
  EXPECT_FALSE(std::filesystem::exists(dir / "no_such_folder"));
  EXPECT_TRUE(std::filesystem::is_empty(dir / "folder"));
  EXPECT_EQ(std::filesystem::status(dir / "fifo").type(), std::filesystem::file_type::fifo);
  EXPECT_FALSE(std::filesystem::exists(dir / "fifo.log"));
}

// A flag given with --resume that disagrees with the recording is refused, not ignored; the first
// run's own command line is taken (here it reaches "already finished").
TEST(SimCli, AResumeRefusesFlagsThatDisagreeWithTheRecording) {
  const auto dir = testing::scratch_dir("sim_resume_flags");
  const std::string config = write_short_config(dir), out = (dir / "s.sqlite").string();
  const std::string first = "sim --config " + config + " --seed 5 --participant 3 --user novice " +
                            "--user-intuitive-angle 1.5 --out " + out;
  ASSERT_EQ(run_mimi(first).status, 0);
  testing::expect_refused(run_mimi(first + " --resume --threads 2"), "is already finished");
  std::ofstream(dir / "other.json") << R"({"practice_episodes": 1})";
  for (const std::string& flag :
       {std::string("--seed 6"), std::string("--participant 4"), std::string("--order AB"),
        std::string("--user expert"), std::string("--user-intuitive-angle 1.4"),
        std::string("--task lander"), "--config " + (dir / "other.json").string()})
    testing::expect_refused(run_mimi("sim --out " + out + " --resume " + flag),
                            flag.substr(0, flag.find(' ')) + " ");
  testing::expect_refused(
      run_mimi("sim --out " + out + " --resume --config " + (dir / "none.json").string()),
      "none.json: cannot read");
}

// --with-pauses is not a recorded setting (it changes no score): a resume given it pauses too.
TEST(SimCli, AResumeWithPausesShowsTheBetweenBlockScreen) {
  const auto dir = testing::scratch_dir("sim_resume_pauses");
  const auto config = dir / "paused.json";
  std::ofstream(config) << R"({"task": "cursor", "practice_episodes": 0, "episodes_per_block": 1,
    "phase_a_interfaces": 2, "phase_b_interfaces": 2, "n_initial": 1, "estimator_steps": 20,
    "estimator_seeds": 1, "threads": 1, "between_block_seconds": 0.5})";
  const std::string out = (dir / "s.sqlite").string();
  {  // a session that recorded nothing yet, as one killed at once leaves it
    CursorSimSource user("adaptive", 0.0, 1);
    SessionSetup setup;
    setup.config = load_study_config(config.string());
    setup.source = {{"kind", "sim"},
                    {"task", "cursor"},
                    {"profile", "adaptive"},
                    {"intuitive_angle", 0.0},
                    {"seed", 1}};
    StudySession::create(out, setup, user);
  }
  const auto r = run_mimi("sim --out " + out + " --resume --with-pauses --json");
  ASSERT_EQ(r.status, 0) << r.err;
  // Four blocks, each followed by its half-second screen but the last.
  EXPECT_GE(nlohmann::json::parse(r.out)["seconds"].get<double>(), 1.5) << r.out;
}

// A participant typed with a leading zero is that number in decimal (CLI11 alone read 010 as
// octal 8 and recorded participant 8).
TEST(SimCli, AParticipantNumberWithALeadingZeroIsDecimal) {
  const auto dir = testing::scratch_dir("sim_participant_decimal");
  const std::string out = (dir / "s.sqlite").string();
  const auto r = run_mimi("sim --config " + write_short_config(dir) + " --participant 010 --out " +
                          out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Recorder::open(out).session().participant, 10);
}

TEST(SimCli, ABadConfigWithForceKeepsTheRecordingItWouldReplace) {
  const auto dir = testing::scratch_dir("sim_force_bad");
  const std::string out = (dir / "s.sqlite").string();
  ASSERT_EQ(run_mimi("sim --config " + write_short_config(dir) + " --out " + out).status, 0);
  const std::string before = testing::recording_text(out);
  std::ofstream(dir / "typo.json") << R"({"episodes_per_blok": 4})";
  const auto r = run_mimi("sim --config " + (dir / "typo.json").string() + " --force --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_EQ(testing::recording_text(out), before);
  EXPECT_TRUE(std::filesystem::exists(dir / "s.log"));
}

TEST(SimCli, ARecordingAnotherProcessWritesIsNeitherResumedNorReplaced) {
  const auto dir = testing::scratch_dir("sim_in_use");
  const std::string config = write_short_config(dir), out = (dir / "s.sqlite").string();
  CursorSimSource user("adaptive", 0.0, 1);
  SessionSetup setup;
  setup.config = load_study_config(config);
  setup.source = {{"kind", "sim"},
                  {"task", "cursor"},
                  {"profile", "adaptive"},
                  {"intuitive_angle", 0.0},
                  {"seed", 1}};
  const auto writer = StudySession::create(out, setup, user);  // holds it, as a running sim would
  const std::string before = testing::recording_text(out);
  for (const std::string flag : {" --resume", " --force"}) {
    const auto r = run_mimi("sim --config " + config + " --out " + out + flag);
    EXPECT_EQ(r.status, 2) << flag;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("is in use"), std::string::npos) << r.err;
  }
  EXPECT_EQ(testing::recording_text(out), before);
}

TEST(SimCli, AFullDiskStopsTheSessionInOneLineAndItResumesOnceThereIsRoom) {
  const auto dir = testing::small_disk_scratch_dir("sim_disk_full");
  const std::string config = write_short_config(dir);
  const std::string whole = (dir / "whole.sqlite").string();
  ASSERT_EQ(run_mimi("sim --config " + config + " --seed 4 --out " + whole).status, 0);
  const testing::SmallDisk disk(dir / "small", "160k");  // room for the first block's episodes only
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (it needs root)";
  const std::string out = (disk.dir / "s.sqlite").string();
  auto r = run_mimi("sim --config " + config + " --seed 4 --out " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("MB free for " + disk.dir.string()), std::string::npos)
      << r.err;  // said when the session started
  // The log's lines come first; the error is the last line, and the only one.
  const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
  EXPECT_EQ(last.rfind("mimi sim: error: cannot write " + out, 0), 0u) << r.err;
  EXPECT_NE(last.find("database or disk is full"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error:"), r.err.rfind("error:")) << r.err;
  EXPECT_GT(Recorder::open(out).episode_count(), 0);
  ASSERT_TRUE(disk.grow("20m"));
  r = run_mimi("sim --resume --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(testing::recording_text(out), testing::recording_text(whole));
}

TEST(SimCli, SigkillAtRandomMomentsThenResumeGivesTheSameRecording) {
  const auto dir = testing::scratch_dir("sim_sigkill");
  const std::string config = write_short_config(dir);
  const std::string whole = (dir / "whole.sqlite").string(),
                    killed = (dir / "killed.sqlite").string();
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(run_mimi("sim --config " + config + " --seed 4 --out " + whole).status, 0);
  // Kills within a third of a whole run's time, however fast this machine is: a few at least.
  const int whole_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                            std::chrono::steady_clock::now() - started)
                                            .count());

  // The recording's status says when the session is done: a kill can land after it is committed
  // as finished but before the process exits, and resuming a finished recording is refused.
  auto finished = [&] {
    if (!std::filesystem::exists(killed)) return false;
    try {
      return Recorder::open(killed).session().status == "finished";
    } catch (const std::exception&) {
      return false;
    }
  };
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> delay_ms(std::max(5, whole_ms / 20),
                                              std::max(10, whole_ms / 3));
  int kills = 0;
  for (int attempt = 0; attempt < 60 && !finished(); ++attempt) {
    const pid_t pid = testing::spawn_mimi(
        {"sim", "--config", config, "--seed", "4", "--out", killed, "--resume"});
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    if (::kill(pid, SIGKILL) == 0) ++kills;
    testing::wait_for(pid);
  }
  // Whatever the kills left, one more resume finishes the session.
  if (!finished()) {
    const auto r = run_mimi("sim --config " + config + " --seed 4 --out " + killed + " --resume");
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_GE(kills, 3);
  EXPECT_EQ(testing::recording_text(killed), testing::recording_text(whole));
}

}  // namespace
}  // namespace mimi
