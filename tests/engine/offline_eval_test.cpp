// Offline evaluation on recordings and CSV datasets made by hand: which blocks are evaluated,
// their true rewards, seeds, scores, rank correlations and condition summaries.
#include "engine/offline_eval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>

#include "engine/recorder.h"
#include "engine/stats.h"
#include "engine/study_config.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

constexpr std::uint64_t kSessionSeed = 7;

// A cursor episode whose command moves the cursor (noise decides how faithfully): a block of
// such episodes carries information, one with noise 1 carries almost none.
EpisodeRecord moving_episode(int block_id, int index, int steps, double noise, double reward,
                             std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  EpisodeRecord e;
  e.block_id = block_id;
  e.index = index;
  e.seed = static_cast<std::uint64_t>(index);
  e.goal = Eigen::Vector2d(0.5, 1.0);
  e.true_reward = reward;
  e.length = steps;
  e.started_at = e.ended_at = utc_now();
  Eigen::Vector2d p(0.5, 0.5);
  for (int t = 0; t < steps; ++t) {
    const Eigen::Vector2d command = Eigen::Vector2d(gauss(rng), gauss(rng)).normalized();
    const Eigen::Vector2d moved =
        ((1 - noise) * command + noise * Eigen::Vector2d(gauss(rng), gauss(rng))).normalized();
    e.steps.push_back({t, 0.0, p, command, moved, {}});
    p = (p + 0.02 * moved).cwiseMax(0.0).cwiseMin(0.999);
  }
  e.final_state = p;
  return e;
}

// Practice (1 block), A (2 blocks), B (2 complete blocks and 1 with one episode of two).
std::string write_recording(const std::filesystem::path& dir) {
  const std::string path = (dir / "hand.sqlite").string();
  StudyConfig config = default_study_config("cursor");
  config.episodes_per_block = 2;
  SessionRecord s;
  s.task = "cursor";
  s.config = to_json(config);
  s.seed = kSessionSeed;
  s.phase_order = "AB";
  s.source = {{"kind", "test"}};
  s.app_version = "test";
  Recorder r = Recorder::create(path, s);
  std::mt19937 rng(1);
  const struct {
    const char* phase;
    int index, episodes;
    double noise, reward;
  } plan[] = {{"practice", 0, 2, 0.0, -0.1}, {"A", 0, 2, 0.9, -0.3},  {"A", 1, 2, 0.1, -0.1},
              {"B", 0, 2, 0.5, -0.2},        {"B", 1, 2, 0.0, -0.08}, {"B", 2, 1, 0.0, -0.08}};
  for (const auto& p : plan) {
    BlockRecord b;
    b.phase = p.phase;
    b.phase_index = p.index;
    b.params = Eigen::VectorXd::Zero(1);
    b.acquisition = "fixed";
    const int id = r.add_block(b);
    for (int i = 0; i < p.episodes; ++i)
      r.add_episode(moving_episode(id, i, 40, p.noise, p.reward + 0.01 * i, rng));
  }
  return path;
}

TEST(OfflineEval, RecordingBlocksAreTheCompleteBlocksOfPhasesAAndB) {
  const auto dir = testing::scratch_dir("offline_eval_blocks");
  const std::string path = write_recording(dir);
  const std::vector<EvalBlock> blocks = recording_blocks(path);
  ASSERT_EQ(blocks.size(), 4u);  // not practice, not the incomplete last block
  const char* phases[] = {"A", "A", "B", "B"};
  const char* conditions[] = {"random", "random", "mimi", "mimi"};
  const double rewards[] = {-0.295, -0.095, -0.195, -0.075};
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const EvalBlock& b = blocks[k];
    EXPECT_EQ(b.file, path);
    ASSERT_TRUE(b.block_id.has_value());
    EXPECT_EQ(*b.block_id, static_cast<int>(k) + 2);
    EXPECT_EQ(b.label, std::to_string(k + 2));
    EXPECT_EQ(b.phase, phases[k]);
    EXPECT_EQ(b.condition, conditions[k]);
    EXPECT_NEAR(b.true_reward, rewards[k], 1e-12);
    ASSERT_EQ(b.episode_rewards.size(), 2u);  // each episode's, in order
    EXPECT_NEAR(b.episode_rewards[1] - b.episode_rewards[0], 0.01, 1e-12);
    EXPECT_EQ(b.first_seed, eval_first_seed(kSessionSeed, b.label));
    ASSERT_EQ(b.episodes.size(), 2u);
    EXPECT_EQ(b.episodes[0].commands.rows(), 40);
    EXPECT_EQ(b.episodes[0].states.rows(), 41);  // the final state last
    EXPECT_FLOAT_EQ(b.episodes[0].states(0, 0), 0.5f);
    EXPECT_EQ(b.task, "cursor");
    EXPECT_EQ(b.params.size(), 1);
  }
  EXPECT_EQ(blocks[0].phase_index, 0);
  EXPECT_EQ(blocks[3].phase_index, 1);
}

TEST(OfflineEval, MissingOrForeignFilesAreClearErrors) {
  const auto dir = testing::scratch_dir("offline_eval_bad");
  std::ofstream(dir / "text.sqlite") << "not a database";
  EXPECT_THROW(recording_blocks((dir / "none.sqlite").string()), std::invalid_argument);
  EXPECT_THROW(recording_blocks((dir / "text.sqlite").string()), std::invalid_argument);
  // A recording with nothing but practice has no block to evaluate.
  SessionRecord s;
  s.task = "cursor";
  s.config = to_json(default_study_config("cursor"));
  s.phase_order = "AB";
  s.source = {{"kind", "test"}};
  Recorder::create((dir / "empty.sqlite").string(), s);
  try {
    recording_blocks((dir / "empty.sqlite").string());
    FAIL() << "an empty recording was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no complete block"), std::string::npos) << e.what();
  }
}

TEST(OfflineEval, FirstSeedDependsOnTheBaseAndTheLabelOnly) {
  EXPECT_EQ(eval_first_seed(3, "12"), eval_first_seed(3, "12"));
  EXPECT_NE(eval_first_seed(3, "12"), eval_first_seed(3, "13"));
  EXPECT_NE(eval_first_seed(3, "12"), eval_first_seed(4, "12"));
  EXPECT_NE(eval_first_seed(0, "a"), eval_first_seed(0, "b"));
}

std::string write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

// Two conditions, two blocks each, two one-step episodes per block; the reward on the final row
// only, as another apparatus might log it.
constexpr const char* kDataset =
    "ep,x0,s0,cond,reward,session\n"
    "1,0.1,0.0,mouse,,p1\n1,,0.1,mouse,-1.5,p1\n2,0.2,0.0,mouse,,p1\n2,,0.2,mouse,-0.5,p1\n"
    "3,0.3,0.0,gaze,,p1\n3,,0.3,gaze,-3,p1\n"
    "4,0.4,0.0,mouse,,p2\n4,,0.4,mouse,-2,p2\n5,0.5,0.0,gaze,-4,p2\n5,,0.5,gaze,,p2\n";

// The columns of kDataset-shaped files.
CsvEvalColumns dataset_columns() {
  CsvEvalColumns c;
  c.x = {"x0"};
  c.s = {"s0"};
  c.episode = "ep";
  c.condition = "cond";
  c.true_reward = "reward";
  return c;
}

TEST(OfflineEval, CsvBlocksAreConditionsOrTheirBlocks) {
  const auto dir = testing::scratch_dir("offline_eval_csv");
  const std::string path = write_text(dir / "d.csv", kDataset);
  CsvEvalColumns c = dataset_columns();
  c.seed = 11;
  std::vector<EvalBlock> blocks = csv_blocks(path, c);
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks[0].label, "mouse");
  EXPECT_EQ(blocks[0].condition, "mouse");
  EXPECT_FALSE(blocks[0].block_id.has_value());
  EXPECT_EQ(blocks[0].episodes.size(), 3u);
  EXPECT_DOUBLE_EQ(blocks[0].true_reward, -4.0 / 3.0);
  EXPECT_DOUBLE_EQ(blocks[1].true_reward, -3.5);
  EXPECT_EQ(blocks[0].episode_rewards.size(), 3u);
  EXPECT_DOUBLE_EQ(
      blocks[0].episode_rewards[0] + blocks[0].episode_rewards[1] + blocks[0].episode_rewards[2],
      -4.0);
  EXPECT_EQ(blocks[1].first_seed, eval_first_seed(11, "gaze"));

  // A session column: each session's episodes of each condition are a block, whose seeds
  // derive from the session alone.
  c.block = "session";
  blocks = csv_blocks(path, c);
  ASSERT_EQ(blocks.size(), 4u);
  const char* expected[][2] = {{"mouse", "p1"}, {"gaze", "p1"}, {"mouse", "p2"}, {"gaze", "p2"}};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(blocks[k].condition, expected[k][0]);
    EXPECT_EQ(blocks[k].label, expected[k][1]);
    EXPECT_EQ(blocks[k].first_seed, eval_first_seed(11, expected[k][1]));
  }
  EXPECT_EQ(blocks[0].episodes.size(), 2u);
  EXPECT_DOUBLE_EQ(blocks[0].true_reward, -1.0);
  EXPECT_DOUBLE_EQ(blocks[3].true_reward, -4.0);
}

TEST(OfflineEval, CsvLabelsMustBeOnePerEpisodeAndRewardsNumbers) {
  const auto dir = testing::scratch_dir("offline_eval_csv_bad");
  CsvEvalColumns c = dataset_columns();
  const auto fails_naming = [&](const std::string& text, const std::string& mentions) {
    const std::string path = write_text(dir / "bad.csv", text);
    try {
      csv_blocks(path, c);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(mentions), std::string::npos) << e.what();
    }
  };
  fails_naming("ep,x0,s0,cond,reward\n1,0.1,0,a,-1\n1,,0.1,b,-1\n", "differs");
  fails_naming("ep,x0,s0,cond,reward\n1,0.1,0,a,\n1,,0.1,a,\n", "every cell is empty");
  fails_naming("ep,x0,s0,cond,reward\n1,0.1,0,a,good\n1,,0.1,a,good\n", "not a finite number");
  fails_naming("ep,x0,s0,cond,score\n1,0.1,0,a,1\n", "'reward' not found");
}

TEST(OfflineEval, ScoresAreSeededAndTooLittleDataIsReported) {
  const auto dir = testing::scratch_dir("offline_eval_score");
  const std::vector<EvalBlock> blocks = recording_blocks(write_recording(dir));
  EstimatorConfig config;
  config.steps = 100;
  const BlockScore a = score_eval_block(blocks[1], Delta{}, config, 2, 1);
  ASSERT_TRUE(a.mi.has_value()) << a.error;
  EXPECT_EQ(a.transitions, 80);
  EXPECT_GT(a.mi_std, 0.0);
  const BlockScore again = score_eval_block(blocks[1], Delta{}, config, 2, 2);
  EXPECT_EQ(*again.mi, *a.mi);  // the same seeds, whatever the threads
  EXPECT_EQ(again.mi_std, a.mi_std);
  // The faithful block carries more information than the noisy one.
  const BlockScore noisy = score_eval_block(blocks[0], Delta{}, config, 2, 1);
  ASSERT_TRUE(noisy.mi.has_value());
  EXPECT_GT(*a.mi, *noisy.mi);
  // An offset longer than the episodes leaves nothing to score: reported, not thrown.
  const BlockScore none = score_eval_block(blocks[1], Delta{45, false}, config, 1, 1);
  EXPECT_FALSE(none.mi.has_value());
  EXPECT_EQ(none.transitions, 0);
  EXPECT_NE(none.error.find("fewer than"), std::string::npos) << none.error;
  EXPECT_EQ(too_little_data(blocks[1], Delta{45, false}, config), none.error);
  EXPECT_EQ(too_little_data(blocks[1], Delta{}, config), "");
  const BlockScore end = score_eval_block(blocks[1], Delta::end(), config, 1, 1);
  EXPECT_TRUE(end.mi.has_value()) << end.error;
  EXPECT_EQ(end.transitions, 80);
}

EvalBlock labelled(const std::string& file, const std::string& condition, double reward) {
  EvalBlock b;
  b.file = file;
  b.condition = condition;
  b.true_reward = reward;
  return b;
}

BlockScore scored(std::optional<double> mi) {
  BlockScore s;
  s.mi = mi;
  return s;
}

TEST(OfflineEval, RankCorrelationPerFileAndPooledOverScoredBlocks) {
  const std::vector<EvalBlock> blocks = {labelled("f1", "A", -3), labelled("f1", "A", -2),
                                         labelled("f1", "B", -1), labelled("f2", "B", -1),
                                         labelled("f2", "B", -2), labelled("f2", "A", -9)};
  const std::vector<BlockScore> scores = {scored(0.1), scored(0.2), scored(0.3),
                                          scored(0.1), scored(0.2), scored(std::nullopt)};
  const RankCorrelation r = rank_correlation(blocks, scores);
  ASSERT_EQ(r.per_file.size(), 2u);
  EXPECT_EQ(r.per_file[0].first, "f1");
  EXPECT_DOUBLE_EQ(r.per_file[0].second, 1.0);
  EXPECT_DOUBLE_EQ(r.per_file[1].second, -1.0);  // the unscored block left out
  // Pooled over five blocks: mi ranks 1.5 3.5 5 1.5 3.5, reward ranks 1 2.5 4.5 4.5 2.5, whose
  // Pearson correlation is 3.25 / 9 (scipy.stats.spearmanr agrees).
  EXPECT_NEAR(r.pooled, 3.25 / 9.0, 1e-12);
  // Per condition, the files pooled: A has two scored blocks, B three (mi ranks 3 1 2 against
  // reward ranks 2.5 2.5 1: uncorrelated).
  ASSERT_EQ(r.per_condition.size(), 2u);
  EXPECT_EQ(r.per_condition[0].first, "A");
  EXPECT_DOUBLE_EQ(r.per_condition[0].second, 1.0);
  EXPECT_EQ(r.per_condition[1].first, "B");
  EXPECT_NEAR(r.per_condition[1].second, 0.0, 1e-12);

  const std::vector<ConditionSummary> c = summarize_conditions(blocks, scores);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].condition, "A");
  EXPECT_EQ(c[0].blocks, 3);
  EXPECT_EQ(c[0].scored, 2);
  EXPECT_NEAR(c[0].mi, 0.15, 1e-12);
  EXPECT_NEAR(c[0].mi_se, 0.05, 1e-12);
  EXPECT_NEAR(c[0].true_reward, -14.0 / 3.0, 1e-12);
  EXPECT_EQ(c[1].condition, "B");
  EXPECT_NEAR(c[1].mi, 0.2, 1e-12);
  EXPECT_TRUE(std::isnan(rank_correlation({blocks[0]}, {scores[0]}).pooled));
}

EvalBlock with_episodes(const std::string& file, const std::string& condition,
                        std::vector<double> rewards) {
  EvalBlock b = labelled(file, condition, 0.0);
  b.episode_rewards = std::move(rewards);
  return b;
}

TEST(OfflineEval, RewardSplitHalfRanksEvenAgainstOddEpisodes) {
  const std::vector<EvalBlock> blocks = {
      with_episodes("f1", "A", {-1, -2, -1, -2}), with_episodes("f1", "A", {-3, -4}),
      with_episodes("f1", "B", {-5, -0.5, -5}),   with_episodes("f2", "B", {-1}),
      with_episodes("f2", "B", {-2, -3}),         with_episodes("f2", "B", {-3, -1})};
  const RankCorrelation r = reward_split_half(blocks);
  // Even-episode means -1 -3 -5 (ranks 3 2 1) against odd ones -2 -4 -0.5 (ranks 2 1 3).
  ASSERT_EQ(r.per_file.size(), 2u);
  EXPECT_NEAR(r.per_file[0].second, -0.5, 1e-12);
  EXPECT_NEAR(r.per_file[1].second, -1.0, 1e-12);  // the one-episode block left out
  EXPECT_DOUBLE_EQ(r.pooled, spearman({-1, -3, -5, -2, -3}, {-2, -4, -0.5, -3, -1}));
  ASSERT_EQ(r.per_condition.size(), 2u);
  EXPECT_NEAR(r.per_condition[0].second, 1.0, 1e-12);
  // A block's halves that agree exactly, across blocks, agree perfectly.
  EXPECT_DOUBLE_EQ(
      reward_split_half({with_episodes("f", "A", {-1, -1}), with_episodes("f", "A", {-2, -2, -2}),
                         with_episodes("f", "A", {-3, -3})})
          .pooled,
      1.0);
}

// Cursor blocks at rotations around the circle, in two files, with a reward set by reward_of.
std::vector<EvalBlock> rotation_blocks(const std::function<double(double, int)>& reward_of) {
  std::vector<EvalBlock> blocks;
  for (int i = 0; i < 60; ++i) {
    const double theta =
        std::fmod(0.05 + 2.0 * std::numbers::pi * i / 60.0, 2.0 * std::numbers::pi);
    EvalBlock b = labelled(i % 2 ? "f1" : "f2", "A", reward_of(theta, i));
    b.task = "cursor";
    b.params = Eigen::VectorXd::Constant(1, theta);
    blocks.push_back(b);
  }
  return blocks;
}

TEST(OfflineEval, InterfaceReferenceRanksWhatTheInterfaceExplains) {
  // A reward that is a smooth function of the rotation, best at 0 and 2 pi: the other blocks
  // predict every block's, across the wrap-around too.
  const auto smooth =
      interface_reference(rotation_blocks([](double t, int) { return std::cos(t); }));
  ASSERT_TRUE(smooth.has_value());
  EXPECT_GT(smooth->rho.pooled, 0.95);
  ASSERT_EQ(smooth->rho.per_file.size(), 2u);
  EXPECT_GT(smooth->rho.per_file[0].second, 0.95);
  EXPECT_GT(smooth->bandwidth, 0.0);
  // A reward the rotation says nothing of (seeded noise): nothing to rank by.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise;
  const auto luck = interface_reference(rotation_blocks([&](double, int) { return noise(rng); }));
  ASSERT_TRUE(luck.has_value());
  EXPECT_LT(std::abs(luck->rho.pooled), 0.35);
  for (const auto& [file, rho] : luck->rho.per_file) EXPECT_LT(std::abs(rho), 0.4) << file;

  // Without interfaces (a CSV dataset), from one file, with mixed tasks, or with too few blocks:
  // no reference.
  std::vector<EvalBlock> csv = {labelled("d", "x", 1), labelled("d", "y", 2),
                                labelled("d", "z", 3)};
  EXPECT_FALSE(interface_reference(csv).has_value());
  std::vector<EvalBlock> one_file = rotation_blocks([](double t, int) { return t; });
  for (EvalBlock& b : one_file) b.file = "f1";
  EXPECT_FALSE(interface_reference(one_file).has_value());
  std::vector<EvalBlock> mixed = rotation_blocks([](double t, int) { return t; });
  mixed[3].task = "lander";
  mixed[3].params = Eigen::VectorXd::Zero(8);
  EXPECT_FALSE(interface_reference(mixed).has_value());
  mixed.resize(2);
  EXPECT_FALSE(interface_reference(mixed).has_value());
}

}  // namespace
}  // namespace mimi
