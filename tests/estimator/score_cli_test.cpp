// `mimi score` through the real binary: one JSON object on success, exit 2 and one stderr line
// for every kind of bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/run_mimi.h"
#include "tests/estimator/test_data.h"

namespace mimi {
namespace {

using testing::run_mimi;

std::string write_csv(const std::string& name, const std::string& text) {
  // One folder per test: ctest runs every test in its own process, possibly in parallel.
  static const auto dir = testing::scratch_dir(
      std::string("score_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

// 10 cursor episodes in the per-step format: state and command on each row, final state last.
std::string cursor_csv() {
  std::ostringstream csv;
  csv << "episode,px,py,cx,cy\n";
  const auto eps = testdata::cursor_episodes(10, 0.0, 0.1, false, 3);
  for (size_t e = 0; e < eps.size(); ++e)
    for (long t = 0; t < eps[e].states.rows(); ++t) {
      csv << e << ',' << std::to_string(eps[e].states(t, 0)) << ','
          << std::to_string(eps[e].states(t, 1));
      if (t < eps[e].commands.rows())
        csv << ',' << std::to_string(eps[e].commands(t, 0)) << ','
            << std::to_string(eps[e].commands(t, 1)) << '\n';
      else
        csv << ",,\n";
    }
  return csv.str();
}

TEST(ScoreCli, PrintsOneJsonObject) {
  const std::string path = write_csv("cursor.csv", cursor_csv());
  const testing::CommandResult r =
      run_mimi("score --input " + path + " --x cx,cy --s px,py --steps 200 --seeds 2 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(testing::count_lines(r.out), 1);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"mi", "mi_std", "seeds", "n_train", "n_val", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["seeds"], 2);
  EXPECT_GT(j["mi"].get<double>(), 0.3);
  EXPECT_GT(j["n_val"].get<int>(), 10);
  // Same seed, other thread count: the same number.
  const testing::CommandResult again = run_mimi(
      "score --input " + path + " --x cx,cy --s px,py --steps 200 --seeds 2 --threads 1 --json");
  EXPECT_EQ(nlohmann::json::parse(again.out)["mi"], j["mi"]);
  const testing::CommandResult end = run_mimi(
      "score --input " + path + " --x cx,cy --s px,py --steps 100 --seeds 1 --delta end --json");
  EXPECT_EQ(end.status, 0) << end.err;
}

void expect_usage_error(const std::string& args, const std::string& fragment) {
  const testing::CommandResult r = run_mimi(args);
  EXPECT_EQ(r.status, 2) << args;
  EXPECT_EQ(testing::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(ScoreCli, BadInputExitsTwoWithOneLine) {
  const std::string good = write_csv("good.csv", cursor_csv());
  const std::string base = " --x cx,cy --s px,py --steps 10 --seeds 1 --json";
  expect_usage_error("score --input /nonexistent/data.csv" + base, "no such file");
  expect_usage_error("score --input /tmp" + base, "/tmp: not a regular file");
  expect_usage_error("score --input " + good + " --x cx,cz --s px,py", "column 'cz' not found");
  expect_usage_error("score --input " + good + " --x cx,cy --s px,cx",
                     "column 'cx' is named as both a command and a state");
  expect_usage_error("score --input " + good + " --x cx,cy --s px,py --episode run",
                     "column 'run' not found");
  expect_usage_error("score --input " + good + base + " --delta 0", "delta");
  std::string text = cursor_csv();
  text[text.find("\n0,") + 3] = 'x';  // the first px cell of episode 0
  const std::string bad = write_csv("nonnum.csv", text);
  expect_usage_error("score --input " + bad + base, "line 2, column 'px'");
  const std::string nan_csv =
      write_csv("nan.csv", "episode,px,py,cx,cy\n0,0.5,0.5,1,0\n0,nan,0.5,1,0\n0,0.54,0.5,,\n");
  expect_usage_error("score --input " + nan_csv + base, "line 3, column 'px': 'nan' is NaN");
  const std::string tiny = write_csv("tiny.csv",
                                     "episode,px,py,cx,cy\n0,0.5,0.5,1,0\n0,0.52,0.5,1,0\n"
                                     "0,0.54,0.5,,\n");
  expect_usage_error("score --input " + tiny + base, "too few samples");
  expect_usage_error("score --input " + good + " --x cx,cy --s px,py --seeds 0", "seeds");
}

}  // namespace
}  // namespace mimi
