// mimi eval end to end on short simulated sessions and a small CSV dataset: the table, the same
// numbers on every run, rho per file and pooled, conditions, the delta sweep, and bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "engine/recorder.h"
#include "engine/stats.h"
#include "support/recording_damage.h"
#include "support/run_mimi.h"
#include "support/short_session.h"

namespace mimi {
namespace {

using testing::count_lines;
using testing::run_mimi;

constexpr const char* kFast = " --seeds 2 --steps 25 --json";  // numbers, not good ones

nlohmann::json eval_json(const std::string& args) {
  const auto r = run_mimi("eval " + args);
  EXPECT_EQ(r.status, 0) << args << ": " << r.err;
  EXPECT_EQ(count_lines(r.out), 1) << r.out;
  return r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

TEST(EvalCli, ScoresEveryBlockOfPhasesAAndBBesideItsTrueReward) {
  const auto dir = testing::scratch_dir("eval_blocks");
  const std::string rec = testing::simulate_short_session(dir, "s", 4);
  const auto j = eval_json(rec + kFast);
  for (const char* key : {"blocks", "spearman", "reward_split_half", "conditions", "delta", "seeds",
                          "steps", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(j.contains("delta_sweep"));
  EXPECT_EQ(j["seeds"], 2);
  EXPECT_EQ(j["delta"], "1");

  const Recorder recorder = Recorder::open(rec);
  std::vector<BlockRecord> scored;  // what the study scored: phases A and B
  for (const BlockRecord& b : recorder.blocks())
    if (b.phase != "practice") scored.push_back(b);
  ASSERT_EQ(j["blocks"].size(), scored.size());
  ASSERT_EQ(scored.size(), 5u);
  std::vector<double> mi, reward;
  for (std::size_t k = 0; k < scored.size(); ++k) {
    const auto& row = j["blocks"][k];
    for (const char* key : {"file", "block", "phase", "mi", "mi_std", "true_reward"})
      EXPECT_TRUE(row.contains(key)) << key;
    EXPECT_EQ(row["file"], rec);
    EXPECT_EQ(row["block"], scored[k].id);
    EXPECT_EQ(row["phase"], scored[k].phase);
    EXPECT_EQ(row["condition"], scored[k].phase == "A" ? "random" : "mimi");
    EXPECT_EQ(row["episodes"], 3);
    // The ground truth is the one the study recorded: the mean of the block's episodes.
    EXPECT_DOUBLE_EQ(row["true_reward"].get<double>(), *scored[k].true_reward);
    ASSERT_TRUE(row["mi"].is_number()) << row.dump();
    EXPECT_GE(row["mi_std"].get<double>(), 0.0);
    mi.push_back(row["mi"]);
    reward.push_back(row["true_reward"]);
  }
  EXPECT_DOUBLE_EQ(j["spearman"]["pooled"].get<double>(), spearman(mi, reward));
  EXPECT_EQ(j["spearman"]["per_file"][rec], j["spearman"]["pooled"]);
  // The ground truth against itself: each block's episodes 0 and 2 against its episode 1.
  std::vector<double> even, odd;
  for (const BlockRecord& b : scored) {
    const std::vector<EpisodeRecord> e = recorder.episodes(b.id, false);
    ASSERT_EQ(e.size(), 3u);
    even.push_back((e[0].true_reward + e[2].true_reward) / 2);
    odd.push_back(e[1].true_reward);
  }
  EXPECT_DOUBLE_EQ(j["reward_split_half"]["pooled"].get<double>(), spearman(even, odd));
  EXPECT_EQ(j["conditions"]["random"]["blocks"], 2);
  EXPECT_EQ(j["conditions"]["mimi"]["blocks"], 3);
  EXPECT_NEAR(j["conditions"]["random"]["mi"].get<double>(), (mi[0] + mi[1]) / 2, 1e-12);
  EXPECT_NEAR(j["conditions"]["mimi"]["true_reward"].get<double>(),
              (reward[2] + reward[3] + reward[4]) / 3, 1e-12);
  EXPECT_NEAR(j["conditions"]["mimi"]["mi_se"].get<double>(), standard_error({mi[2], mi[3], mi[4]}),
              1e-12);

  // The seeds derive from the recording, so the numbers never change, whatever the threads.
  const auto again = eval_json(rec + kFast + std::string(" --threads 1"));
  EXPECT_EQ(again["blocks"], j["blocks"]);
  const auto plain = run_mimi("eval " + rec + " --seeds 1 --steps 10");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find("spearman"), std::string::npos);
  EXPECT_NE(plain.out.find("even and its odd episodes"), std::string::npos);
  EXPECT_NE(plain.out.find("random"), std::string::npos);
}

// A command too large for the estimator's float (written by an older version from a network
// stream) leaves its block unscored, with why; the others are scored.
TEST(EvalCli, ABlockWhoseDataCannotBeScoredIsSaidAndTheOthersAreScored) {
  const auto dir = testing::scratch_dir("eval_unscorable");
  const std::string rec = testing::simulate_short_session(dir, "s", 4);
  const int block = Recorder::open_to_read(rec).blocks()[1].id;
  ASSERT_EQ(testing::exec_sql(rec,
                              "UPDATE steps SET command = '[1e39, 0.0]' WHERE t = 1 AND "
                              "episode_id = (SELECT MIN(id) FROM episodes WHERE block_id = " +
                                  std::to_string(block) + ")"),
            1);
  const auto j = eval_json(rec + kFast);
  ASSERT_EQ(j["blocks"].size(), 5u);
  EXPECT_TRUE(j["blocks"][0]["mi"].is_null());
  EXPECT_NE(j["blocks"][0]["error"].get<std::string>().find("its data cannot be scored: episode 1 "
                                                            "of 3, step 1: command is NaN or Inf"),
            std::string::npos)
      << j["blocks"][0].dump();
  for (std::size_t k = 1; k < 5; ++k) EXPECT_TRUE(j["blocks"][k]["mi"].is_number()) << k;
}

TEST(EvalCli, TwoRecordingsArePooledAndEachNamed) {
  const auto dir = testing::scratch_dir("eval_two");
  const std::string a = testing::simulate_short_session(dir, "a", 1);
  const std::string b = testing::simulate_short_session(dir, "b", 2, "--user-intuitive-angle 1.5");
  const auto j = eval_json(a + " " + b + kFast);
  ASSERT_EQ(j["blocks"].size(), 10u);
  EXPECT_EQ(j["spearman"]["per_file"].size(), 2u);
  std::vector<double> mi, reward, mi_a, reward_a, mi_b_phase, reward_b_phase;
  for (const auto& row : j["blocks"]) {
    mi.push_back(row["mi"]);
    reward.push_back(row["true_reward"]);
    if (row["phase"] == "B") {
      mi_b_phase.push_back(row["mi"]);
      reward_b_phase.push_back(row["true_reward"]);
    }
    if (row["file"] == a) {
      mi_a.push_back(row["mi"]);
      reward_a.push_back(row["true_reward"]);
    }
  }
  EXPECT_DOUBLE_EQ(j["spearman"]["pooled"].get<double>(), spearman(mi, reward));
  EXPECT_DOUBLE_EQ(j["spearman"]["per_file"][a].get<double>(), spearman(mi_a, reward_a));
  // The paper's figure: phase B's blocks of every participant pooled.
  EXPECT_DOUBLE_EQ(j["spearman"]["per_condition"]["mimi"].get<double>(),
                   spearman(mi_b_phase, reward_b_phase));
  EXPECT_TRUE(j["spearman"]["per_condition"].contains("random"));
  EXPECT_EQ(j["conditions"]["random"]["blocks"], 4);
  // Two recordings of one task: the interface-only reference, per file and pooled.
  ASSERT_TRUE(j.contains("interface_rho")) << j.dump();
  EXPECT_EQ(j["interface_rho"]["per_file"].size(), 2u);
  EXPECT_GT(j["interface_rho"]["bandwidth"].get<double>(), 0.0);
  // Plain text names each condition's rho; two files are too few for the interface reference.
  const auto plain = run_mimi("eval " + a + " " + b + " --seeds 1 --steps 10");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find("condition mimi"), std::string::npos) << plain.out;
  EXPECT_NE(plain.err.find("interface_rho rests on 2 files"), std::string::npos) << plain.err;
  // The first file's blocks score the same alone as beside another file.
  const auto alone = eval_json(a + kFast);
  for (std::size_t k = 0; k < alone["blocks"].size(); ++k)
    EXPECT_EQ(alone["blocks"][k], j["blocks"][k]);
}

TEST(EvalCli, DeltaSweepGivesRhoPerOffset) {
  const auto dir = testing::scratch_dir("eval_sweep");
  const std::string rec = testing::simulate_short_session(dir, "s", 6);
  const auto j = eval_json(rec + " --delta-sweep 1,3,end" + kFast);
  ASSERT_TRUE(j.contains("delta_sweep"));
  ASSERT_EQ(j["delta_sweep"].size(), 3u);
  EXPECT_EQ(j["delta_sweep"][0]["delta"], "1");
  EXPECT_EQ(j["delta_sweep"][1]["delta"], "3");
  EXPECT_EQ(j["delta_sweep"][2]["delta"], "end");
  EXPECT_EQ(j["delta_sweep"][0]["pooled"], j["spearman"]["pooled"]);  // the main delta's
  for (const auto& row : j["delta_sweep"]) {
    EXPECT_TRUE(row["per_file"].contains(rec));
    EXPECT_EQ(row["scored"], 5);
  }
  // The sweep's delta-3 rho is what --delta 3 gives.
  const auto three = eval_json(rec + " --delta 3" + kFast);
  EXPECT_EQ(three["spearman"]["pooled"], j["delta_sweep"][1]["pooled"]);
  EXPECT_EQ(three["delta"], "3");
  const auto plain = run_mimi("eval " + rec + " --delta-sweep 1,end --seeds 1 --steps 10");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find("by time offset"), std::string::npos) << plain.out;
}

// Two conditions of a made-up apparatus: in "direct" the command moves the state, in "noise" it
// hardly does; three blocks (sessions) each.
std::string write_dataset(const std::filesystem::path& dir) {
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::ostringstream csv;
  csv.precision(10);
  csv << "trial,ux,uy,px,py,interface,session,score\n";
  int trial = 0;
  for (const char* condition : {"direct", "noise"})
    for (int session = 0; session < 3; ++session)
      for (int e = 0; e < 2; ++e, ++trial) {
        const double reward =
            std::string(condition) == "direct" ? -1.0 - 0.1 * session : -3.0 + 0.1 * e;
        double px = 0.5, py = 0.5;
        for (int t = 0; t <= 40; ++t) {
          const double ux = gauss(rng), uy = gauss(rng);
          csv << trial << ',';
          if (t < 40)
            csv << ux << ',' << uy;
          else
            csv << ',';
          csv << ',' << px << ',' << py << ',' << condition << ",s" << session << ',' << reward
              << '\n';
          const double w = std::string(condition) == "direct" ? 1.0 : 0.05;
          px += 0.02 * (w * ux + (1 - w) * gauss(rng));
          py += 0.02 * (w * uy + (1 - w) * gauss(rng));
        }
      }
  const auto path = dir / "dataset.csv";
  std::ofstream(path) << csv.str();
  return path.string();
}

TEST(EvalCli, CsvDatasetIsScoredPerCondition) {
  const auto dir = testing::scratch_dir("eval_csv");
  const std::string csv = write_dataset(dir);
  const std::string columns =
      "--csv " + csv +
      " --x ux,uy --s px,py --episode trial --condition interface --true-reward score";
  const std::string fits = " --seeds 2 --steps 200 --json";  // enough to tell the two apart
  const auto j = eval_json(columns + fits);
  ASSERT_EQ(j["blocks"].size(), 2u);
  EXPECT_EQ(j["blocks"][0]["block"], "direct");
  EXPECT_EQ(j["blocks"][0]["condition"], "direct");
  EXPECT_EQ(j["blocks"][0]["episodes"], 6);
  EXPECT_NEAR(j["blocks"][0]["true_reward"].get<double>(), -1.1, 1e-12);
  EXPECT_GT(j["blocks"][0]["mi"].get<double>(), j["blocks"][1]["mi"].get<double>() + 0.3);
  EXPECT_DOUBLE_EQ(j["spearman"]["per_file"][csv].get<double>(), 1.0);
  EXPECT_TRUE(j["conditions"]["noise"]["mi_se"].is_null());  // one block: no standard error
  EXPECT_FALSE(j.contains("interface_rho"));  // a dataset's conditions have no parameters

  // With a block column each session of a condition is a block of its own.
  const auto blocks = eval_json(columns + " --block session" + kFast);
  ASSERT_EQ(blocks["blocks"].size(), 6u);
  EXPECT_EQ(blocks["blocks"][1]["block"], "s1");
  EXPECT_EQ(blocks["blocks"][4]["block"], "s1");
  EXPECT_EQ(blocks["blocks"][4]["condition"], "noise");
  EXPECT_EQ(blocks["conditions"]["direct"]["blocks"], 3);
  EXPECT_TRUE(blocks["conditions"]["direct"]["mi_se"].is_number());
  // Only the conditions asked for.
  const auto direct = eval_json(columns + " --conditions direct" + fits);
  ASSERT_EQ(direct["blocks"].size(), 1u);
  EXPECT_EQ(direct["blocks"][0], j["blocks"][0]);
  // Another base seed, other fits.
  const auto reseeded = eval_json(columns + " --conditions direct --seed 1" + fits);
  EXPECT_NE(reseeded["blocks"][0]["mi"], direct["blocks"][0]["mi"]);
}

TEST(EvalCli, BadInputIsOneLineAndExit2) {
  const auto dir = testing::scratch_dir("eval_bad");
  const std::string rec = testing::simulate_short_session(dir, "s", 3);
  const std::string csv = write_dataset(dir);
  std::ofstream(dir / "text.sqlite") << "not a database";
  std::ofstream(dir / "empty.csv") << "";
  // A lander recording beside the cursor one: their rewards do not rank on one scale.
  std::ofstream(dir / "lander.json") << R"({"task": "lander", "practice_episodes": 0,
    "episodes_per_block": 1, "phase_a_interfaces": 1, "phase_b_interfaces": 1, "n_initial": 1,
    "estimator_steps": 20, "estimator_seeds": 1, "threads": 1})";
  const std::string lander = (dir / "l.sqlite").string();
  ASSERT_EQ(run_mimi("sim --config " + (dir / "lander.json").string() + " --out " + lander).status,
            0);
  const std::string cols =
      " --x ux,uy --s px,py --episode trial --condition interface --true-reward score";
  // The same recording under other names.
  const std::string link = (dir / "link.sqlite").string();
  std::filesystem::create_symlink(rec, link);
  const std::string dotted = (dir / "." / std::filesystem::path(rec).filename()).string();
  struct Case {
    std::string args, mentions;
  };
  for (const Case& c : {Case{"eval " + (dir / "none.sqlite").string(), "none.sqlite"},
                        Case{"eval " + (dir / "text.sqlite").string(), "text.sqlite"},
                        Case{"eval " + rec + " --delta 0", "--delta"},
                        Case{"eval " + rec + " --delta soon", "soon"},
                        Case{"eval " + rec + " --delta-sweep 1,,end", "--delta-sweep"},
                        Case{"eval " + rec + " --delta-sweep 1,x", "'x'"},
                        Case{"eval " + rec + " --delta-sweep 1,end,1", "1 is named twice"},
                        Case{"eval " + rec + " " + rec, "twice"},
                        Case{"eval " + rec + " " + link, "are the same recording"},
                        Case{"eval " + rec + " " + dotted, "are the same recording"},
                        Case{"eval " + rec + " " + lander, "evaluate one task at a time"},
                        Case{"eval " + rec + " --seed 3", "--seed"},
                        Case{"eval " + rec + " --x ux", "--x"},
                        Case{"eval", "recordings"},
                        Case{"eval --csv " + csv + " " + rec + cols, "not both"},
                        Case{"eval --csv " + csv + " --x ux --s px", "--condition"},
                        Case{"eval --csv " + csv +
                                 " --x ux,uz --s px,py --episode trial --condition interface "
                                 "--true-reward score",
                             "'uz'"},
                        Case{"eval --csv " + csv + cols + " --block nope", "'nope'"},
                        Case{"eval --csv " + (dir / "empty.csv").string() + cols, "empty.csv"},
                        Case{"eval --csv " + (dir / "none.csv").string() + cols, "none.csv"},
                        Case{"eval --csv " + csv + cols + " --conditions direct,mouse", "'mouse'"},
                        Case{"eval " + rec + " --conditions A", "--conditions"},
                        Case{"eval " + rec + " --delta 400", "no block has the data"},
                        Case{"eval " + rec + " --seeds 0", "--seeds"}}) {
    const auto r = run_mimi(c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(count_lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

}  // namespace
}  // namespace mimi
