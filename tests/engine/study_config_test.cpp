#include "engine/study_config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "engine/study_session.h"
#include "support/mutations.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

std::string error_of(const nlohmann::json& j) {
  try {
    parse_study_config(j, "study.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(StudyConfig, DefaultsAreThePapers) {
  const StudyConfig cursor = default_study_config("cursor");
  EXPECT_EQ(cursor.practice_episodes, 10);
  EXPECT_EQ(cursor.phase_a_interfaces, 5);
  EXPECT_EQ(cursor.phase_b_interfaces, 30);
  EXPECT_EQ(cursor.n_initial, 5);
  EXPECT_EQ(cursor.episodes_per_block, 10);
  EXPECT_EQ(cursor.step_period_ms, 75);
  EXPECT_EQ(cursor.practice_params, Eigen::VectorXd::Zero(1));
  const StudyConfig lander = default_study_config("lander");
  EXPECT_EQ(lander.practice_episodes, 5);
  EXPECT_EQ(lander.phase_a_interfaces, 3);
  EXPECT_EQ(lander.phase_b_interfaces, 20);
  EXPECT_EQ(lander.n_initial, 3);
  EXPECT_EQ(lander.step_period_ms, 20);
  EXPECT_EQ(lander.practice_params.size(), 8);
}

TEST(StudyConfig, AssetsSpellOutTheDefaults) {
  for (const std::string task : {"cursor", "lander"}) {
    const StudyConfig file =
        load_study_config(std::string(MIMI_SOURCE_DIR) + "/assets/" + task + "_study.json");
    EXPECT_EQ(to_json(file), to_json(default_study_config(task))) << task;
  }
}

TEST(StudyConfig, KeysOverrideTheTasksDefaults) {
  const StudyConfig c =
      parse_study_config({{"task", "lander"}, {"phase_b_interfaces", 4}, {"delta", "end"}}, "x");
  EXPECT_EQ(c.phase_b_interfaces, 4);
  EXPECT_EQ(c.phase_a_interfaces, 3);
  EXPECT_EQ(c.delta, "end");
  EXPECT_EQ(parse_study_config({{"delta", 5}}, "x").delta, "5");
  EXPECT_EQ(default_study_config("cursor").text_scale, 1.0);
  EXPECT_EQ(parse_study_config({{"text_scale", 1.75}}, "x").text_scale, 1.75);
  EXPECT_EQ(parse_study_config({{"rest_min_seconds", 90}}, "x").rest_min_seconds, 90.0);
  EXPECT_EQ(to_json(parse_study_config(to_json(c), "x")), to_json(c));
}

TEST(StudyConfig, ErrorsNameTheKey) {
  EXPECT_NE(error_of({{"phase_b_blocks", 3}}).find("unknown key 'phase_b_blocks'"),
            std::string::npos);
  EXPECT_NE(error_of({{"episodes_per_block", "ten"}}).find("episodes_per_block"),
            std::string::npos);
  EXPECT_NE(error_of({{"episodes_per_block", 0}}).find("episodes_per_block"), std::string::npos);
  EXPECT_NE(error_of({{"order", "CD"}}).find("order"), std::string::npos);
  EXPECT_NE(error_of({{"acquisition", "ucb"}}).find("acquisition"), std::string::npos);
  EXPECT_NE(error_of({{"delta", 0}}).find("delta"), std::string::npos);
  EXPECT_NE(error_of({{"task", "pong"}}).find("task"), std::string::npos);
  EXPECT_NE(error_of({{"practice_params", {1.0, 2.0}}}).find("practice_params"), std::string::npos);
  EXPECT_NE(error_of({{"task", "lander"}, {"practice_params", {2, 0, 0, 0, 0, 0, 0, 0}}})
                .find("practice_params: linear interface: w00 = 2 is outside [-1, 1]"),
            std::string::npos);
  EXPECT_NE(error_of({{"between_block_seconds", -1}}).find("between_block_seconds"),
            std::string::npos);
  EXPECT_NE(error_of({{"n_initial", 40}}).find("n_initial"), std::string::npos);
  EXPECT_NE(error_of({{"rest_min_seconds", -5}}).find("rest_min_seconds: must be in 0..3600"),
            std::string::npos);
  EXPECT_NE(error_of({{"text_scale", 4}}).find("must be in 0.5..3, got 4"), std::string::npos);
  for (const nlohmann::json& bad : {nlohmann::json(0.4), nlohmann::json(3.5), nlohmann::json("2")})
    EXPECT_NE(error_of({{"text_scale", bad}}).find("text_scale"), std::string::npos) << bad;
  EXPECT_NE(error_of(nlohmann::json::array()).find("object"), std::string::npos);
  for (const std::string& e : {error_of({{"x", 1}}), error_of({{"order", 3}})})
    EXPECT_EQ(e.rfind("study.json", 0), 0u) << e;
}

TEST(StudyConfig, FilesThatCannotBeRead) {
  const auto dir = testing::scratch_dir("study_config");
  EXPECT_THROW(load_study_config((dir / "missing.json").string()), std::invalid_argument);
  std::ofstream(dir / "huge.json") << "{\"episodes_per_block\": 1e400}";
  EXPECT_THROW(load_study_config((dir / "huge.json").string()), std::invalid_argument);
  std::ofstream(dir / "bad.json") << "{\"task\": ";
  try {
    load_study_config((dir / "bad.json").string());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
}

TEST(StudyConfig, CounterbalancedByParticipant) {
  StudyConfig c;
  EXPECT_EQ(phase_order(c, 0), "AB");
  EXPECT_EQ(phase_order(c, 1), "BA");
  EXPECT_EQ(phase_order(c, 12), "AB");
  c.order = "BA";
  EXPECT_EQ(phase_order(c, 2), "BA");
}

// Hand-edited configs gone wrong: each is taken, and then plans a study and round-trips, or it is
// one line naming the file.
TEST(StudyConfig, DamagedConfigFilesAreTakenOrRefusedInOneLine) {
  const auto dir = testing::scratch_dir("study_config_damaged");
  const std::string path = (dir / "study.json").string();
  int taken = 0, refused = 0;
  for (const std::string task : {"cursor", "lander"}) {
    std::ifstream in(std::string(MIMI_SOURCE_DIR) + "/assets/" + task + "_study.json");
    const std::string good((std::istreambuf_iterator<char>(in)), {});
    std::vector<std::string> inputs = testing::damaged_copies(good, 300, 11);
    for (std::string& text : testing::damaged_value_copies(nlohmann::json::parse(good), 300, 12))
      inputs.push_back(std::move(text));
    for (const std::string& text : inputs) {
      std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
      const bool ok = testing::taken_or_refused_in_one_line(text, [&](const std::string&) {
        const StudyConfig c = load_study_config(path);
        EXPECT_EQ(to_json(parse_study_config(to_json(c), "again")), to_json(c)) << text;
        for (const std::string order : {"AB", "BA"}) EXPECT_FALSE(plan_blocks(c, order).empty());
      });
      (ok ? taken : refused) += 1;
    }
  }
  EXPECT_GT(taken, 20);  // the damage is not all fatal: a changed digit is still a config
  EXPECT_GT(refused, 600);
}

}  // namespace
}  // namespace mimi
