// mimi export end to end: the CSV tables hold exactly what the recording holds, `mimi eval --csv`
// on the exported steps gives the recording's scores, and existing tables are never overwritten
// unless asked.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/recorder.h"
#include "support/csv_table.h"
#include "support/run_mimi.h"
#include "support/short_session.h"

namespace mimi {
namespace {

using testing::count_lines;
using testing::CsvTable;
using testing::read_csv;
using testing::run_mimi;

constexpr const char* kTables[] = {"session.csv",       "blocks.csv", "episodes.csv", "steps.csv",
                                   "questionnaire.csv", "events.csv", "notes.csv"};

// The cell as the double it was written from; an empty cell is a missing value.
std::optional<double> number(const std::string& cell) {
  if (cell.empty()) return std::nullopt;
  return std::strtod(cell.c_str(), nullptr);  // as pandas and R parse it
}

void expect_vector(const CsvTable& t, std::size_t row, const std::string& name,
                   const Eigen::VectorXd& v) {
  for (int i = 0; i < v.size(); ++i)
    EXPECT_EQ(number(t.at(row, name + "_" + std::to_string(i))), v[i]) << name << " row " << row;
}

TEST(ExportCli, TablesHoldWhatTheRecordingHolds) {
  const auto dir = testing::scratch_dir("export_roundtrip");
  const std::string rec = testing::simulate_short_session(dir, "s", 5);
  const auto out = dir / "tables";
  const auto r = run_mimi("export " + rec + " --out " + out.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(count_lines(r.out), 1);
  const auto report = nlohmann::json::parse(r.out);
  const Recorder recorder = Recorder::open(rec);

  const SessionRecord s = recorder.session();
  const CsvTable session = read_csv(out / "session.csv");
  ASSERT_EQ(session.rows.size(), 1u);
  EXPECT_EQ(session.at(0, "task"), s.task);
  EXPECT_EQ(session.at(0, "seed"), std::to_string(s.seed));
  EXPECT_EQ(session.at(0, "phase_order"), s.phase_order);
  EXPECT_EQ(session.at(0, "status"), "finished");
  EXPECT_EQ(session.at(0, "started_at"), s.started_at);
  EXPECT_EQ(session.at(0, "source_profile"), "adaptive");
  EXPECT_EQ(session.at(0, "config_episodes_per_block"), "3");
  EXPECT_EQ(session.at(0, "config_questionnaire"), "1");
  EXPECT_EQ(session.at(0, "config_practice_params_0"), "0");

  const std::vector<BlockRecord> blocks = recorder.blocks();
  const CsvTable block_rows = read_csv(out / "blocks.csv");
  ASSERT_EQ(block_rows.rows.size(), blocks.size());
  EXPECT_EQ(report["rows"]["blocks.csv"], blocks.size());
  const CsvTable episode_rows = read_csv(out / "episodes.csv");
  const CsvTable step_rows = read_csv(out / "steps.csv");
  std::size_t episode_row = 0, step_row = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const BlockRecord& b = blocks[k];
    EXPECT_EQ(block_rows.at(k, "block_id"), std::to_string(b.id));
    EXPECT_EQ(block_rows.at(k, "phase"), b.phase);
    EXPECT_EQ(block_rows.at(k, "phase_index"), std::to_string(b.phase_index));
    EXPECT_EQ(block_rows.at(k, "acquisition"), b.acquisition);
    expect_vector(block_rows, k, "params", b.params);
    EXPECT_EQ(number(block_rows.at(k, "mi")), b.mi);
    EXPECT_EQ(number(block_rows.at(k, "mi_std")), b.mi_std);
    EXPECT_EQ(number(block_rows.at(k, "true_reward")), b.true_reward);
    EXPECT_EQ(number(block_rows.at(k, "predicted_mean")), b.predicted_mean);
    EXPECT_EQ(number(block_rows.at(k, "proposal_seconds")), b.proposal_seconds);
    const std::vector<EpisodeRecord> episodes = recorder.episodes(b.id, true);
    EXPECT_EQ(block_rows.at(k, "episodes"), std::to_string(episodes.size()));
    for (const EpisodeRecord& e : episodes) {
      const std::size_t i = episode_row++;
      ASSERT_LT(i, episode_rows.rows.size());
      EXPECT_EQ(episode_rows.at(i, "episode_id"), std::to_string(e.id));
      EXPECT_EQ(episode_rows.at(i, "block_id"), std::to_string(b.id));
      EXPECT_EQ(episode_rows.at(i, "phase"), b.phase);
      EXPECT_EQ(episode_rows.at(i, "idx"), std::to_string(e.index));
      EXPECT_EQ(episode_rows.at(i, "seed"), std::to_string(e.seed));
      expect_vector(episode_rows, i, "goal", e.goal);
      EXPECT_EQ(episode_rows.at(i, "success"), e.success ? "1" : "0");
      EXPECT_EQ(number(episode_rows.at(i, "true_reward")), e.true_reward);
      EXPECT_EQ(episode_rows.at(i, "length"), std::to_string(e.length));
      expect_vector(episode_rows, i, "final_state", e.final_state);
      EXPECT_EQ(episode_rows.at(i, "ended_at"), e.ended_at);
      // Its steps, then a row with its final state.
      for (const StepRecord& st : e.steps) {
        const std::size_t j = step_row++;
        ASSERT_LT(j, step_rows.rows.size());
        EXPECT_EQ(step_rows.at(j, "episode_id"), std::to_string(e.id));
        EXPECT_EQ(step_rows.at(j, "t"), std::to_string(st.t));
        EXPECT_EQ(step_rows.at(j, "final"), "0");
        EXPECT_EQ(number(step_rows.at(j, "episode_true_reward")), e.true_reward);
        EXPECT_EQ(number(step_rows.at(j, "wall_time")), st.wall_time);
        expect_vector(step_rows, j, "state", st.state);
        expect_vector(step_rows, j, "command", st.command);
        expect_vector(step_rows, j, "action", st.action);
      }
      const std::size_t j = step_row++;
      ASSERT_LT(j, step_rows.rows.size());
      EXPECT_EQ(step_rows.at(j, "final"), "1");
      EXPECT_EQ(step_rows.at(j, "t"), std::to_string(e.length));
      expect_vector(step_rows, j, "state", e.final_state);
      EXPECT_EQ(step_rows.at(j, "command_0"), "");
      EXPECT_EQ(step_rows.at(j, "wall_time"), "");
    }
  }
  EXPECT_EQ(episode_row, episode_rows.rows.size());
  EXPECT_EQ(step_row, step_rows.rows.size());
  EXPECT_EQ(report["rows"]["steps.csv"], step_rows.rows.size());

  const CsvTable answers = read_csv(out / "questionnaire.csv");
  const std::vector<QuestionnaireRecord> questionnaires = recorder.questionnaires();
  ASSERT_EQ(questionnaires.size(), 2u);
  ASSERT_EQ(answers.rows.size(), 10u);
  for (std::size_t q = 0; q < questionnaires.size(); ++q) {
    for (std::size_t item = 0; item < 4; ++item) {
      EXPECT_EQ(answers.at(5 * q + item, "phase"), questionnaires[q].phase);
      EXPECT_EQ(answers.at(5 * q + item, "likert"), std::to_string(questionnaires[q].likert[item]));
      EXPECT_EQ(answers.at(5 * q + item, "submitted_by"), "participant");
    }
    EXPECT_EQ(answers.at(5 * q + 4, "text"), questionnaires[q].text);
    EXPECT_EQ(answers.at(5 * q + 4, "likert"), "");
  }
  EXPECT_TRUE(testing::partial_files(out).empty());
}

TEST(ExportCli, EvalOfTheExportedStepsGivesTheRecordingsScores) {
  const auto dir = testing::scratch_dir("export_eval");
  const int seed = 8;
  const std::string rec = testing::simulate_short_session(dir, "s", seed);
  const auto out = dir / "tables";
  ASSERT_EQ(run_mimi("export " + rec + " --out " + out.string()).status, 0);
  const std::string common = " --delta 2 --seeds 2 --steps 25 --json";
  const auto from_recording = run_mimi("eval " + rec + common);
  ASSERT_EQ(from_recording.status, 0) << from_recording.err;
  // The export's block_id column names the blocks, and the session seed is the seeds' base.
  const std::string csv_columns =
      " --x command_0,command_1 --s state_0,state_1 --episode episode_id --condition phase"
      " --block block_id --true-reward episode_true_reward";
  const auto from_csv = run_mimi("eval --csv " + (out / "steps.csv").string() + csv_columns +
                                 " --seed " + std::to_string(seed) + common);
  ASSERT_EQ(from_csv.status, 0) << from_csv.err;
  const auto a = nlohmann::json::parse(from_recording.out), b = nlohmann::json::parse(from_csv.out);
  std::map<std::string, nlohmann::json> csv_blocks;
  for (const auto& block : b["blocks"]) csv_blocks[block["block"].get<std::string>()] = block;
  ASSERT_EQ(a["blocks"].size(), 5u);
  EXPECT_EQ(csv_blocks.size(), 6u);  // and the practice block
  for (const auto& block : a["blocks"]) {
    const std::string label = std::to_string(block["block"].get<int>());
    ASSERT_TRUE(csv_blocks.count(label)) << label;
    const nlohmann::json& twin = csv_blocks[label];
    EXPECT_EQ(twin["phase"], block["phase"]);
    EXPECT_EQ(twin["transitions"], block["transitions"]);
    EXPECT_EQ(twin["true_reward"], block["true_reward"]);
    EXPECT_FALSE(block["mi"].is_null());
    EXPECT_EQ(twin["mi"], block["mi"]) << "block " << label;
    EXPECT_EQ(twin["mi_std"], block["mi_std"]) << "block " << label;
  }
  // Without the practice block, the same table: rho and the conditions' means too.
  const auto phases = run_mimi("eval --csv " + (out / "steps.csv").string() + csv_columns +
                               " --conditions A,B --seed " + std::to_string(seed) + common);
  ASSERT_EQ(phases.status, 0) << phases.err;
  const auto c = nlohmann::json::parse(phases.out);
  EXPECT_EQ(c["blocks"].size(), 5u);
  EXPECT_EQ(c["spearman"]["pooled"], a["spearman"]["pooled"]);
  EXPECT_EQ(c["conditions"]["A"]["mi"], a["conditions"]["random"]["mi"]);
  EXPECT_EQ(c["conditions"]["B"]["true_reward_se"], a["conditions"]["mimi"]["true_reward_se"]);
}

TEST(ExportCli, RefusesToOverwriteTablesUnlessForced) {
  const auto dir = testing::scratch_dir("export_overwrite");
  const std::string rec = testing::simulate_short_session(dir, "s", 2);
  const auto out = dir / "tables";
  ASSERT_EQ(run_mimi("export " + rec + " --out " + out.string()).status, 0);
  const std::string steps = testing::read_text(out / "steps.csv");
  std::ofstream(out / "blocks.csv") << "edited by hand\n";
  auto r = run_mimi("export " + rec + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_text(out / "blocks.csv"), "edited by hand\n");

  // One table in the way is enough to refuse, and nothing else is written.
  const auto other = dir / "other";
  std::filesystem::create_directories(other);
  std::ofstream(other / "questionnaire.csv") << "mine\n";
  r = run_mimi("export " + rec + " --out " + other.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(std::filesystem::exists(other / "steps.csv"));
  EXPECT_EQ(testing::read_text(other / "questionnaire.csv"), "mine\n");

  // Nor with --force, when a table's name is a folder: the tables before it stay as they were.
  std::filesystem::create_directory(out / "steps.csv.d");
  std::filesystem::rename(out / "steps.csv", out / "steps.csv.d" / "steps.csv");
  std::filesystem::rename(out / "steps.csv.d", out / "steps.csv");
  r = run_mimi("export " + rec + " --out " + out.string() + " --force");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("steps.csv is not a file"), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_text(out / "blocks.csv"), "edited by hand\n");
  std::filesystem::rename(out / "steps.csv" / "steps.csv", out / "steps.csv.d");
  std::filesystem::remove(out / "steps.csv");
  std::filesystem::rename(out / "steps.csv.d", out / "steps.csv");

  r = run_mimi("export " + rec + " --out " + out.string() + " --force");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(testing::read_text(out / "blocks.csv"), "edited by hand\n");
  EXPECT_EQ(testing::read_text(out / "steps.csv"), steps);
}

TEST(ExportCli, BadInputIsOneLineAndExit2) {
  const auto dir = testing::scratch_dir("export_bad");
  std::ofstream(dir / "text.sqlite") << "not a database";
  std::ofstream(dir / "a_file") << "x";
  const std::string rec = testing::simulate_short_session(dir, "s", 1);
  // A byte flipped inside a stored value, which SQLite's checks pass.
  const std::string damaged = (dir / "damaged.sqlite").string();
  std::filesystem::copy_file(rec, damaged);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(damaged.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE steps SET command = '[0.5, 0' || char(2) || ']' WHERE t = 3",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  struct Case {
    std::string args, mentions;
  };
  for (const Case& c :
       {Case{"export " + (dir / "none.sqlite").string() + " --out " + (dir / "o1").string(),
             "none.sqlite"},
        Case{"export " + (dir / "text.sqlite").string() + " --out " + (dir / "o2").string(),
             "text.sqlite"},
        Case{"export " + damaged + " --out " + (dir / "o3").string(),
             "damaged.sqlite is damaged: its steps.command is not valid JSON"},
        Case{"export " + rec + " --out " + (dir / "a_file").string(), "a_file"},
        // A mistyped parent is refused, not made (it was: the whole tree of folders).
        Case{"export " + rec + " --out " + (dir / "typo" / "tables").string(), "no folder"},
        Case{"export " + rec, "--out"}}) {
    const auto r = run_mimi(c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(count_lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "o1"));
  EXPECT_FALSE(std::filesystem::exists(dir / "o2"));
  EXPECT_FALSE(std::filesystem::exists(dir / "o3"));
  EXPECT_FALSE(std::filesystem::exists(dir / "typo"));
  // A trailing slash still names the folder.
  const auto slash = run_mimi("export " + rec + " --out " + (dir / "o4").string() + "/");
  EXPECT_EQ(slash.status, 0) << slash.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "o4" / "steps.csv"));
}

}  // namespace
}  // namespace mimi
