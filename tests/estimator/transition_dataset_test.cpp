// Episodes -> (x_t, s_t, s_t+delta), the split and the standardisation; the CSV reader.
#include "estimator/transition_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "estimator/episode_csv.h"
#include "support/mutations.h"

namespace mimi {
namespace {

EpisodeData ramp(int steps, float offset) {
  EpisodeData e;
  e.commands.resize(steps, 1);
  e.states.resize(steps + 1, 1);
  for (int t = 0; t <= steps; ++t) {
    e.states(t, 0) = offset + t;
    if (t < steps) e.commands(t, 0) = offset + 0.5f + t;
  }
  return e;
}

TEST(Transitions, DeltaOneTwoAndEndStayWithinTheEpisode) {
  const std::vector<EpisodeData> eps = {ramp(3, 0.0f), ramp(2, 100.0f)};
  const TransitionSet one = build_transitions(eps, Delta{});
  ASSERT_EQ(one.size(), 5);
  EXPECT_EQ(one.s_next(0, 2), 3.0f);  // last step of episode 0 -> its final state
  EXPECT_EQ(one.s(0, 3), 100.0f);     // episode 1 starts fresh
  EXPECT_EQ(one.x(0, 4), 101.5f);
  const TransitionSet two = build_transitions(eps, Delta{2, false});
  ASSERT_EQ(two.size(), 3);  // 2 from episode 0, 1 from episode 1
  EXPECT_EQ(two.s_next(0, 1), 3.0f);
  EXPECT_EQ(two.s_next(0, 2), 102.0f);
  const TransitionSet end = build_transitions(eps, Delta::end());
  ASSERT_EQ(end.size(), 5);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(end.s_next(0, i), 3.0f);
  for (int i = 3; i < 5; ++i) EXPECT_EQ(end.s_next(0, i), 102.0f);
}

TEST(Transitions, ParseDelta) {
  EXPECT_EQ(parse_delta("3").steps, 3);
  EXPECT_TRUE(parse_delta("end").to_end);
  for (const char* bad : {"0", "-1", "x", "", "2x"})
    EXPECT_THROW(parse_delta(bad), std::invalid_argument) << bad;
}

TEST(Transitions, BadEpisodesAreClearErrors) {
  EpisodeData e = ramp(3, 0.0f);
  e.commands(1, 0) = std::numeric_limits<float>::quiet_NaN();
  try {
    build_transitions({ramp(2, 0.0f), e}, Delta{});
    FAIL();
  } catch (const std::invalid_argument& err) {
    EXPECT_STREQ(err.what(), "episode 2 of 2, step 1: command is NaN or Inf");
  }
  EpisodeData short_states = ramp(3, 0.0f);
  short_states.states.conservativeResize(3, 1);
  EXPECT_THROW(build_transitions({short_states}, Delta{}), std::invalid_argument);
}

TEST(Transitions, SplitIsSeededAndStandardisedOnTrain) {
  TransitionSet d{Eigen::MatrixXf(1, 100), Eigen::MatrixXf(2, 100), Eigen::MatrixXf(2, 100)};
  for (int i = 0; i < 100; ++i) {
    d.x(0, i) = 3.0f * i + 7.0f;
    d.s.col(i) << 5.0f, -2.0f * i;  // first feature constant: only centred
    d.s_next.col(i) << 1.0f * i, 0.5f * i;
  }
  std::mt19937_64 a(1), b(1), c(2);
  const SplitSets s1 = split_and_standardize(d, 0.9, 5, a);
  const SplitSets s2 = split_and_standardize(d, 0.9, 5, b);
  const SplitSets s3 = split_and_standardize(d, 0.9, 5, c);
  EXPECT_EQ(s1.train.size(), 90);
  EXPECT_EQ(s1.val.size(), 10);
  EXPECT_EQ(s1.val.x, s2.val.x);
  EXPECT_NE(s1.val.x, s3.val.x);
  EXPECT_NEAR(s1.train.x.mean(), 0.0f, 1e-5f);
  EXPECT_NEAR(s1.train.x.array().square().mean(), 1.0f, 1e-4f);
  EXPECT_NEAR(s1.train.s_next.row(1).array().square().mean(), 1.0f, 1e-4f);
  EXPECT_TRUE((s1.train.s.row(0).array() == 0.0f).all());
  EXPECT_THROW(
      split_and_standardize(
          d.size() ? TransitionSet{d.x.leftCols(40), d.s.leftCols(40), d.s_next.leftCols(40)} : d,
          0.9, 5, a),
      std::invalid_argument);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("mimi_est_" + name);
  std::ofstream(path) << text;
  return path.string();
}

std::string csv_error(const std::string& text, std::vector<std::string> x = {"cx", "cy"}) {
  const std::string path = write_temp("bad.csv", text);
  try {
    read_episode_csv(path, x, {"px", "py"}, "episode");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeCsv, ReadsEpisodesWithTheirFinalStates) {
  const std::string path = write_temp("ok.csv",
                                      "episode,px,py,cx,cy\n"
                                      "a,0.5,0.5,1,0\n"
                                      "a,0.52,0.5,0,1\n"
                                      "a,0.52,0.52,,\n"
                                      "\"b\",0.5,0.5,-1,0\n"
                                      "b,0.48,0.5,,\n");
  const CsvEpisodes c = read_episode_csv(path, {"cx", "cy"}, {"px", "py"}, "episode");
  ASSERT_EQ(c.episodes.size(), 2u);
  EXPECT_EQ(c.ids[1], "b");
  EXPECT_EQ(c.episodes[0].commands.rows(), 2);
  EXPECT_EQ(c.episodes[0].states.rows(), 3);
  EXPECT_FLOAT_EQ(c.episodes[0].states(2, 1), 0.52f);
  EXPECT_FLOAT_EQ(c.episodes[1].commands(0, 0), -1.0f);
  EXPECT_EQ(build_transitions(c.episodes, Delta{}).size(), 3);
  // The byte order mark Excel writes before the header is not part of its first name.
  const std::string bom = write_temp("bom.csv",
                                     "\xEF\xBB\xBF"
                                     "episode,px,py,cx,cy\na,0.5,0.5,1,0\na,0.52,0.5,,\n");
  EXPECT_EQ(read_episode_csv(bom, {"cx", "cy"}, {"px", "py"}, "episode").episodes.size(), 1u);
}

TEST(EpisodeCsv, ErrorsNameTheLineAndColumn) {
  EXPECT_NE(
      csv_error("episode,px,py,cx,cy\na,1,1,1,1\n", {"cx", "cz"}).find("column 'cz' not found"),
      std::string::npos);
  EXPECT_NE(csv_error("episode,px,py,cx,cy\na,1,1,1,1\na,1,abc,1,1\n")
                .find("line 3, column 'py': 'abc' is not a number"),
            std::string::npos);
  EXPECT_NE(csv_error("episode,px,py,cx,cy\na,1,nan,1,1\n").find("line 2, column 'py'"),
            std::string::npos);
  EXPECT_NE(csv_error("episode,px,py,cx,cy\na,1,1,inf,1\na,1,1,1,1\n").find("NaN, Inf"),
            std::string::npos);
  EXPECT_NE(csv_error("episode,px,py,cx,cy\na,1,1,1\n").find("line 2: 4 cells"), std::string::npos);
  EXPECT_NE(csv_error("episode,px,py,cx,cy\na,1,1,1,1\nb,1,1,1,1\na,1,1,1,1\n").find("contiguous"),
            std::string::npos);
  // Two columns of one name: neither is picked silently.
  EXPECT_NE(csv_error("episode,px,py,cx,cx\na,1,1,1,1\n", {"cx"})
                .find("column 'cx' appears more than once in the header"),
            std::string::npos);
  EXPECT_NE(csv_error("").find("empty file"), std::string::npos);
  EXPECT_NE(csv_error("episode,px,py,cx,cy\n").find("no data rows"), std::string::npos);
  EXPECT_THROW(read_episode_csv("/nonexistent/x.csv", {"a"}, {"b"}, "episode"),
               std::invalid_argument);
  EXPECT_THROW(split_column_list("a,,b", "--x"), std::invalid_argument);
}

// A lab's own CSV, damaged in copying or by a spreadsheet: read whole, with the states one row
// longer than the commands in each episode, or one line naming the file.
TEST(EpisodeCsv, DamagedFilesAreReadOrRefusedInOneLine) {
  const std::string good =
      "episode,px,py,cx,cy,reward\n"
      "a,0.5,0.5,1,0,-0.1\n"
      "a,0.52,0.5,0,1,\n"
      "a,0.52,0.52,,,\n"
      "\"b\",0.5,0.5,-1,0,-0.2\n"
      "b,0.48,0.5,0.5,0.5,\n"
      "b,0.49,0.51,,,\n";
  int taken = 0;
  for (const std::string& text : testing::damaged_copies(good, 400, 51)) {
    const std::string path = write_temp("damaged.csv", text);
    taken += testing::taken_or_refused_in_one_line(text, [&](const std::string&) {
      const CsvEpisodes c =
          read_episode_csv(path, {"cx", "cy"}, {"px", "py"}, "episode", {"reward"});
      ASSERT_EQ(c.ids.size(), c.episodes.size());
      ASSERT_EQ(c.labels.size(), c.episodes.size());
      for (const EpisodeData& e : c.episodes) {
        EXPECT_EQ(e.states.rows(), e.commands.rows() + 1) << text;
        EXPECT_TRUE(e.states.allFinite() && e.commands.allFinite()) << text;
      }
    });
  }
  EXPECT_GT(taken, 20);
}

}  // namespace
}  // namespace mimi
