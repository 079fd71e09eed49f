// The scripts a researcher runs around mimi: scripts/figures.py on simulated sessions, and
// scripts/sweep's listing, Slurm script and a tiny grid run with GNU parallel.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/recorder.h"
#include "support/run_mimi.h"
#include "support/short_session.h"

namespace mimi {
namespace {

using testing::CommandResult;
using testing::count_lines;

// Runs a shell command line, capturing what it printed (as run_mimi does for mimi).
CommandResult run_shell(const std::string& command) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(std::rand());
  const auto out = dir / ("script_out_" + tag), err = dir / ("script_err_" + tag);
  const int raw =
      std::system((command + " </dev/null >" + out.string() + " 2>" + err.string()).c_str());
  CommandResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = testing::read_text(out);
  r.err = testing::read_text(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

const std::string kPython = "/usr/bin/python3";
const std::string kFigures = std::string(MIMI_SOURCE_DIR) + "/scripts/figures.py";
const std::string kSweep = std::string(MIMI_SOURCE_DIR) + "/scripts/sweep";

bool python_can_plot() {
  return run_shell(kPython + " -c 'import numpy, scipy, matplotlib'").status == 0;
}

TEST(FiguresScript, DrawsEveryFigureFromSimulatedSessions) {
  if (!python_can_plot())
    GTEST_SKIP() << kPython << " lacks numpy, scipy or matplotlib (scripts/setup installs "
                 << "python3-numpy python3-scipy python3-matplotlib)";
  const auto dir = testing::scratch_dir("figures");
  const std::string a = testing::simulate_short_session(dir, "a", 1);
  const std::string b = testing::simulate_short_session(dir, "b", 2, "--user-intuitive-angle 0.8");
  const std::string c = testing::simulate_short_session(dir, "c", 3);
  const auto eval =
      testing::run_mimi("eval " + a + " " + b + " " + c + " --seeds 1 --steps 20 --json");
  ASSERT_EQ(eval.status, 0) << eval.err;
  std::ofstream(dir / "eval.json") << eval.out;

  const auto out = dir / "figures";
  const auto r = run_shell(kPython + " " + kFigures + " " + a + " " + b + " " + c + " --out " +
                           out.string() + " --eval " + (dir / "eval.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;  // every block had an eval score
  // The two rhos of mi_vs_reward's title are mimi eval's pooled spearman and reward_split_half.
  const auto report = nlohmann::json::parse(eval.out);
  const auto printed = [&](const std::string& before) {
    const auto at = r.err.find(before);
    return at == std::string::npos ? -2.0 : std::stod(r.err.substr(at + before.size()));
  };
  ASSERT_TRUE(report["spearman"]["pooled"].is_number()) << eval.out;
  ASSERT_TRUE(report["reward_split_half"]["pooled"].is_number()) << eval.out;
  EXPECT_NEAR(printed("mi_vs_reward: rho "), report["spearman"]["pooled"].get<double>(), 1e-4)
      << r.err;
  EXPECT_NEAR(printed("halves agree at rho "), report["reward_split_half"]["pooled"].get<double>(),
              1e-4)
      << r.err;
  for (const char* name :
       {"reward_vs_episodes", "mi_vs_episodes", "mi_vs_reward", "final_theta", "trajectories"}) {
    for (const char* ext : {".png", ".pdf"}) {
      const auto path = out / (std::string(name) + ext);
      ASSERT_TRUE(std::filesystem::exists(path)) << path;
      // A figure with axes, lines and text, not an empty canvas.
      EXPECT_GT(std::filesystem::file_size(path), 12000u) << path;
    }
    EXPECT_EQ(testing::read_text(out / (std::string(name) + ".png")).substr(1, 3), "PNG");
    EXPECT_EQ(testing::read_text(out / (std::string(name) + ".pdf")).substr(0, 5), "%PDF-");
  }
}

TEST(FiguresScript, BadInputIsOneLineAndExit2) {
  if (!python_can_plot()) GTEST_SKIP() << kPython << " lacks numpy, scipy or matplotlib";
  const auto dir = testing::scratch_dir("figures_bad");
  std::ofstream(dir / "text.sqlite") << "not a database";
  const std::string rec = testing::simulate_short_session(dir, "a", 1);
  const std::string out = " --out " + (dir / "figs").string();
  for (const std::string& args :
       {(dir / "none.sqlite").string() + out, (dir / "text.sqlite").string() + out,
        rec + out + " --eval " + (dir / "text.sqlite").string(),
        rec + out + " --trajectory-session 3", rec}) {
    const auto r = run_shell(kPython + " " + kFigures + " " + args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "figs" / "mi_vs_reward.png"));
}

TEST(SweepScript, DryRunListsTheGrid) {
  const auto dir = testing::scratch_dir("sweep_dry");
  const std::string config = testing::write_short_session_config(dir);
  const auto r = run_shell(kSweep + " --out " + (dir / "grid").string() +
                           " --tasks cursor,lander --profiles adaptive,novice,pilot --angles 0,1.5"
                           " --seeds 1-3 --config cursor=" +
                           config + " --dry-run");
  ASSERT_EQ(r.status, 0) << r.err;
  // cursor: 2 users x 2 angles x 3 seeds; lander: its pilot x 3 seeds, without an angle.
  EXPECT_EQ(count_lines(r.out), 15) << r.out;
  EXPECT_NE(r.out.find("cursor_novice_a1.5_s3.sqlite"), std::string::npos);
  EXPECT_NE(r.out.find("lander_pilot_s2.sqlite"), std::string::npos);
  EXPECT_EQ(r.out.find("lander_pilot_a"), std::string::npos);
  EXPECT_NE(r.out.find("--user-intuitive-angle 1.5"), std::string::npos);
  EXPECT_NE(r.out.find("--participant 3"), std::string::npos);
  EXPECT_NE(r.out.find("--config " + config), std::string::npos);
  EXPECT_NE(r.err.find("lander has no user 'adaptive'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "grid"));  // a dry run writes nothing

  for (const char* bad : {" --tasks pong", " --seeds x", " --angles left", " --jobs 0",
                          " --profiles wizard", " --config /no/such.json", " --order CA"}) {
    const auto e = run_shell(kSweep + " --out " + (dir / "g").string() + bad + " --dry-run");
    EXPECT_EQ(e.status, 2) << bad;
    EXPECT_EQ(count_lines(e.err), 1) << bad << ": " << e.err;
  }
}

TEST(SweepScript, WritesASlurmJobArray) {
  const auto dir = testing::scratch_dir("sweep_slurm");
  const auto script = dir / "sweep.slurm";
  const auto r =
      run_shell(kSweep + " --out " + (dir / "grid").string() +
                " --angles 0,1,2 --seeds 4,5 --mimi /cluster/bin/mimi --slurm " + script.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = testing::read_text(script);
  EXPECT_NE(text.find("#SBATCH --array=0-5"), std::string::npos) << text;
  EXPECT_NE(text.find("SLURM_ARRAY_TASK_ID"), std::string::npos);
  const std::string jobs = testing::read_text(dir / "grid" / "jobs.txt");
  EXPECT_EQ(count_lines(jobs), 6);
  EXPECT_NE(jobs.find("/cluster/bin/mimi sim --task cursor --user adaptive --seed 5"),
            std::string::npos)
      << jobs;
  EXPECT_FALSE(
      std::filesystem::exists(dir / "grid" / "cursor_adaptive_a0_s4.sqlite"));  // nothing ran
}

TEST(SweepScript, RunsATinyGridWithParallelThenEvaluates) {
  if (run_shell("command -v parallel").status != 0)
    GTEST_SKIP() << "GNU parallel is missing (Debian package parallel; scripts/setup installs it)";
  const auto dir = testing::scratch_dir("sweep_run");
  const std::string config = testing::write_short_session_config(dir);
  const auto grid = dir / "grid";
  const std::string args = " --out " + grid.string() + " --angles 0,1.5 --seeds 1 --config " +
                           config + " --jobs 2 --threads 2 --mimi " + MIMI_BINARY +
                           " --eval --eval-seeds 1 --eval-steps 20";
  auto r = run_shell(kSweep + args);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"cursor_adaptive_a0_s1", "cursor_adaptive_a1.5_s1"}) {
    EXPECT_TRUE(std::filesystem::exists(grid / (std::string(name) + ".sqlite"))) << name;
    const auto summary =
        nlohmann::json::parse(testing::read_text(grid / (std::string(name) + ".json")));
    EXPECT_TRUE(summary["finished"].get<bool>()) << name;
    // --threads reaches the sessions (the short config says 1).
    EXPECT_EQ(Recorder::open((grid / (std::string(name) + ".sqlite")).string())
                  .session()
                  .config["threads"],
              2);
  }
  const auto eval = nlohmann::json::parse(testing::read_text(grid / "eval_cursor.json"));
  EXPECT_EQ(eval["spearman"]["per_file"].size(), 2u);
  EXPECT_EQ(eval["blocks"].size(), 10u);
  // Again: the finished sessions are skipped, the evaluation the same.
  const auto before = testing::read_text(grid / "cursor_adaptive_a0_s1.json");
  r = run_shell(kSweep + args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(testing::read_text(grid / "cursor_adaptive_a0_s1.json"), before);
  EXPECT_EQ(nlohmann::json::parse(testing::read_text(grid / "eval_cursor.json"))["blocks"],
            eval["blocks"]);
}

}  // namespace
}  // namespace mimi
