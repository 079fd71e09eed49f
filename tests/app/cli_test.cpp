// End to end through the mimi executable: help, errors, pilot, render, bench.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/run_mimi.h"
#include "support/short_session.h"

namespace mimi {
namespace {

using testing::count_lines;
using testing::run_mimi;

TEST(Cli, HelpListsEverySubcommand) {
  const auto r = run_mimi("--help");
  EXPECT_EQ(r.status, 0);
  const char* subcommands[] = {"pilot", "render", "bench", "score",  "propose", "sim",
                               "study", "replay", "eval",  "export", "hands"};
  for (const char* sub : subcommands) EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
  for (const char* sub : subcommands) {
    const auto h = run_mimi(std::string(sub) + " --help");
    EXPECT_EQ(h.status, 0) << sub;
    EXPECT_NE(h.out.find("Usage"), std::string::npos) << sub;
  }
}

TEST(Cli, UnknownSubcommandOrFlagIsOneLineAndExit2) {
  for (const char* args : {"frobnicate", "", "pilot --wings 3", "pilot --episodes many",
                           "pilot --task pong", "render", "bench nothing"}) {
    const auto r = run_mimi(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  EXPECT_NE(run_mimi("frobnicate").err.find("frobnicate"), std::string::npos);
  EXPECT_NE(run_mimi("bench nothing").err.find("benchmark: nothing not in"), std::string::npos);
}

TEST(Cli, ASeedIsAWholeNumberThatFits) {
  for (const char* seed : {"-5", "1.5", "12abc", "18446744073709551616"}) {
    const std::string args = std::string("pilot --task cursor --episodes 1 --seed ") + seed;
    const auto r = run_mimi(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--seed: " + std::string(seed) + " is not a whole number"),
              std::string::npos)
        << r.err;
  }
  EXPECT_EQ(run_mimi("pilot --task cursor --episodes 1 --seed 18446744073709551615").status, 0);
  EXPECT_EQ(run_mimi("sim --task cursor --seed -1 --out unused.sqlite").status, 2);
}

// CLI11's Range lets "nan" through; a NaN intuitive angle ran into the session and stopped it
// at its first step with a recording left behind.
TEST(Cli, ANumberFlagRefusesNanInfinityAndDegrees) {
  const auto dir = testing::scratch_dir("number_flags");
  const std::string out = (dir / "session.sqlite").string();
  const std::string sim = "sim --task cursor --out " + out + " --user-intuitive-angle ";
  for (const std::string& bad : std::vector<std::string>{
           sim + "nan", sim + "-inf", sim + "90", "study --user-intuitive-angle nan",
           "study --text-scale nan", "pilot --task cursor --aim-offset nan",
           "pilot --task cursor --aim-noise inf", "send x.sqlite --period-ms nan",
           "hands --min-span nan"}) {
    const auto r = run_mimi(bad);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_EQ(count_lines(r.err), 1) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("is not a number from"), std::string::npos) << bad << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  const auto ok = run_mimi("pilot --task cursor --episodes 1 --aim-offset -6.28 --aim-noise 1e-3");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

// A whole number is read in decimal whatever its leading zeros; hex and exponents are refused.
TEST(Cli, AWholeNumberFlagIsDecimal) {
  const auto ten = run_mimi("pilot --task cursor --episodes 010 --json");
  ASSERT_EQ(ten.status, 0) << ten.err;
  EXPECT_EQ(nlohmann::json::parse(ten.out)["episodes"], 10);
  for (const char* bad : {"0x10", "1e1", "", "+", "1.0"})
    testing::expect_refused(run_mimi(std::string("pilot --task cursor --episodes '") + bad + "'"),
                            "--episodes: ");
  testing::expect_refused(run_mimi("pilot --task cursor --pad center"),
                          "--pad is for --task lander");
}

// A newline or an escape sequence in a name the user gave stays inside the one error line.
TEST(Cli, AnErrorIsOneLineWhateverTheNameHolds) {
  const auto r = run_mimi("sim --config \"$(printf 'x\\ny\\033[2J.json')\" --out unused.sqlite");
  testing::expect_refused(r, "x?y?[2J.json");
  // The range's ends are printed precisely enough to tell the value from them.
  testing::expect_refused(run_mimi("sim --user-intuitive-angle -6.28319 --out unused.sqlite"),
                          "-6.28319 is not a number from -6.283185 to 6.283185");
  // A Latin-1 name (0xe9, a lone byte) is folded; UTF-8 is kept as it is.
  const auto latin1 = run_mimi("sim --config \"$(printf 'caf\\351.json')\" --out unused.sqlite");
  testing::expect_refused(latin1, "caf?.json");
  testing::expect_refused(run_mimi("sim --config caf\u00e9.json --out unused.sqlite"),
                          "caf\u00e9.json");
}

// A log line names files too: the same bytes are folded there, on the console and in the log
// file beside a session's recording.
TEST(Cli, ALogLineIsOneLineWhateverTheNameHolds) {
  const auto dir = testing::scratch_dir("cli_log_names");
  const std::string odd = (dir / "a\nb\x1b[2J\xe9.sqlite").string();
  std::filesystem::rename(testing::simulate_short_session(dir, "s", 1), odd);
  const auto r = run_mimi("export '" + odd + "' --out " + (dir / "csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("a?b?[2J?.sqlite to "), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  const auto sim = run_mimi("sim --config \"$(printf 'x\\ny\\033[2J.json')\" --out unused.sqlite");
  EXPECT_EQ(sim.err.find('\x1b'), std::string::npos);
}

TEST(Cli, PilotPrintsOneJsonObject) {
  const auto r = run_mimi("pilot --task lander --pad center --episodes 5 --seed 3 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 1);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"episodes", "mean_return", "success_rate", "crash_rate", "steps_per_second"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["episodes"], 5);
  // Seeded: the same command gives the same returns.
  const auto again = nlohmann::json::parse(
      run_mimi("pilot --task lander --pad center --episodes 5 --seed 3 --json").out);
  EXPECT_EQ(j["mean_return"], again["mean_return"]);
}

// File names are bytes: one that is not UTF-8 (Latin-1, from an old drive) shows as U+FFFD in a
// report, which stays one JSON object; it was an internal error (nlohmann refuses such strings).
TEST(Cli, AFileNameThatIsNotUtf8StillGivesOneJsonObject) {
  const auto dir = testing::scratch_dir("not_utf8_names");
  const std::string file = (dir / "caf\xe9.sqlite").string();
  const auto sim = run_mimi("sim --config " + testing::write_short_session_config(dir) +
                            " --seed 1 --out " + file + " --json");
  ASSERT_EQ(sim.status, 0) << sim.err;
  EXPECT_EQ(count_lines(sim.out), 1);
  EXPECT_TRUE(nlohmann::json::accept(sim.out)) << sim.out;
  const auto sessions = run_mimi("sessions " + dir.string() + " --json");
  ASSERT_EQ(sessions.status, 0) << sessions.err;
  const auto listed = nlohmann::json::parse(sessions.out);
  ASSERT_EQ(listed["sessions"].size(), 1u);
  EXPECT_EQ(listed["sessions"][0]["file"], (dir / "caf\xef\xbf\xbd.sqlite").string());
  const auto eval = run_mimi("eval " + file + " --seeds 1 --steps 20 --json");
  ASSERT_EQ(eval.status, 0) << eval.err;
  EXPECT_TRUE(nlohmann::json::accept(eval.out)) << eval.out;
}

TEST(Cli, CursorPilotIsTheOracle) {
  const auto r = run_mimi("pilot --task cursor --episodes 10 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["mean_return"].get<double>(), -0.0769, 1e-3);
  EXPECT_EQ(j["success_rate"], 1.0);
}

// The reward puts weight 1 - p (about 0.92) on d_last, the distance the final step starts from, and
// the 0.02 step lattice sets it: aiming 0.2 rad off ends from nearer than aiming straight.
TEST(Cli, CursorPilotShowsHowTheRewardJudgesAnOffAim) {
  auto fly = [](const std::string& aim) {
    const auto r = run_mimi("pilot --task cursor --episodes 200 --json " + aim);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const auto straight = fly(""), off = fly("--aim-offset 0.2");
  EXPECT_NEAR(straight["mean_last_distance"].get<double>(), 0.06, 1e-9);
  EXPECT_LT(off["mean_last_distance"].get<double>(), 0.055);
  EXPECT_GT(off["mean_return"].get<double>(), straight["mean_return"].get<double>() + 0.005);
  EXPECT_EQ(off["aim_offset"], 0.2);
  const auto noisy = fly("--aim-noise 0.15 --seed 4");
  EXPECT_LT(noisy["mean_return"].get<double>(), straight["mean_return"].get<double>());
  EXPECT_EQ(fly("--aim-noise 0.15 --seed 4")["mean_return"], noisy["mean_return"]);
  const auto lander = run_mimi("pilot --task lander --episodes 1 --aim-noise 0.1");
  EXPECT_EQ(lander.status, 2);
  EXPECT_NE(lander.err.find("for --task cursor"), std::string::npos) << lander.err;
}

TEST(Cli, RenderWritesAPng) {
  const auto dir = testing::scratch_dir("render");
  const auto png = (dir / "frame.png").string();
  const auto r = run_mimi("render --task lander --seed 2 --steps 50 --out " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat image = cv::imread(png);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 600);
  EXPECT_EQ(image.rows, 400);
  EXPECT_TRUE(testing::partial_files(dir).empty());

  const auto cursor = (dir / "cursor.png").string();
  ASSERT_EQ(
      run_mimi("render --task cursor --steps 5 --width 300 --height 300 --out " + cursor).status,
      0);
  EXPECT_EQ(cv::imread(cursor).cols, 300);
}

TEST(Cli, RenderRefusesBadOutputs) {
  const auto dir = testing::scratch_dir("render_bad");
  auto r = run_mimi("render --task cursor --out " + (dir / "frame.jpg").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos);
  r = run_mimi("render --task cursor --out " + (dir / "missing" / "frame.png").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  // The extension in capitals is a PNG all the same.
  r = run_mimi("render --task cursor --out " + (dir / "frame.PNG").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "frame.PNG"));
}

}  // namespace
}  // namespace mimi
