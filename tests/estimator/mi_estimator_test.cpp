// The estimator's scores on data with known mutual information, and its contracts: determinism
// across thread counts, cancellation, divergence, bad data.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "estimator/fork_join.h"
#include "estimator/multi_seed.h"
#include "tests/estimator/test_data.h"

namespace mimi {
namespace {

EstimatorConfig quick(int steps) {
  EstimatorConfig c;
  c.steps = steps;
  return c;
}

TEST(GaussianChannel, ScoreRisesWithAlphaAndStaysBelowTheTruth) {
  const EstimatorConfig config = quick(600);
  double previous = -1.0;
  for (double alpha : {0.5, 1.5, 3.0}) {
    const TransitionSet data = testdata::gaussian_channel(3000, alpha, 11);
    const MultiSeedResult r = score_seeds(data, config, 2, 0, 2);
    const double truth = testdata::gaussian_channel_mi(alpha);
    SCOPED_TRACE("alpha " + std::to_string(alpha) + " truth " + std::to_string(truth) + " score " +
                 std::to_string(r.mean));
    EXPECT_EQ(r.diverged, 0);
    EXPECT_GT(r.mean, previous + 0.1);
    EXPECT_LT(r.mean, truth + 0.1);
    // Plentiful data: a large part of the true value.
    EXPECT_GT(r.mean, 0.6 * truth);
    previous = r.mean;
  }
}

TEST(GaussianChannel, IndependentCommandsScoreNearZero) {
  TransitionSet data = testdata::gaussian_channel(2000, 2.0, 12);
  std::mt19937_64 rng(3);
  std::normal_distribution<float> g;
  for (float& v : data.x.reshaped()) v = g(rng);  // x now independent of everything
  const MultiSeedResult r = score_seeds(data, quick(600), 2, 0, 2);
  EXPECT_NEAR(r.mean, 0.0, 0.06);
}

// Short episodes (at most 30 steps, 20 of them) so that every noise level gives about the same
// amount of data, and position cannot stand in for the goal (DESIGN.md's pitfall).
double cursor_score(double rotation, double noise, bool unrelated, int seeds = 2) {
  const TransitionSet data =
      build_transitions(testdata::cursor_episodes(20, rotation, noise, unrelated, 5, 30), Delta{});
  return score_seeds(data, quick(600), seeds, 0, 2).mean;
}

TEST(CursorData, LessNoiseScoresHigherUnderEveryRotation) {
  for (double rotation : {0.0, 1.0, 3.0}) {
    const double low = cursor_score(rotation, 0.1, false);
    const double mid = cursor_score(rotation, 0.6, false);
    const double high = cursor_score(rotation, 2.0, false);
    SCOPED_TRACE("rotation " + std::to_string(rotation) + ": " + std::to_string(low) + " " +
                 std::to_string(mid) + " " + std::to_string(high));
    EXPECT_GT(low, mid + 0.2);
    EXPECT_GT(mid, high + 0.1);
  }
}

TEST(CursorData, UnrelatedCommandsScoreNearZero) {
  // A critic fitted on ~500 samples of independent data overfits a little, so its validation
  // bound sits slightly below 0 (measured: about -0.13), never clearly above.
  const double score = cursor_score(0.0, 0.1, true);
  EXPECT_LT(score, 0.1);
  EXPECT_GT(score, -0.25);
}

TEST(CursorData, SpreadAcrossSeedsOnAnIntuitiveInterface) {
  // ~230 transitions (10 quick episodes), ~23 validation samples: DESIGN.md's pitfall.
  const TransitionSet data =
      build_transitions(testdata::cursor_episodes(10, 0.0, 0.1, false, 8), Delta{});
  ASSERT_GT(data.size(), 200);
  ASSERT_LT(data.size(), 260);
  const MultiSeedResult r = score_seeds(data, EstimatorConfig{}, 10, 0, 2);
  RecordProperty("transitions", static_cast<int>(data.size()));
  RecordProperty("mean_nats", std::to_string(r.mean));
  RecordProperty("std_nats", std::to_string(r.std));
  std::printf("cursor %ld transitions: score %.3f +- %.3f nats over 10 seeds\n", data.size(),
              r.mean, r.std);
  EXPECT_GT(r.std, 0.0);
  EXPECT_LT(r.std, 0.6);
}

TEST(Estimator, SameSeedSameBitsWhateverTheThreads) {
  const TransitionSet data = testdata::gaussian_channel(500, 1.0, 13);
  const EstimatorConfig config = quick(150);
  const FitResult one = fit_and_score(data, config, 42);
  ForkJoin pool(2);
  const FitResult two = fit_and_score(data, config, 42, nullptr, &pool);
  EXPECT_EQ(one.score, two.score);
  EXPECT_EQ(one.train_bound, two.train_bound);
  const MultiSeedResult serial = score_seeds(data, config, 3, 40, 1);
  const MultiSeedResult parallel = score_seeds(data, config, 3, 40, 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(serial.fits[k].score, parallel.fits[k].score);
  EXPECT_EQ(serial.fits[2].score, one.score);  // seed 42 = first seed 40 + 2
  EXPECT_NE(serial.fits[0].score, serial.fits[1].score);
}

// Sanitizers slow every training step about tenfold; the contract is checked in plain builds.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr double kCancelLimitMs = 500.0;
#else
constexpr double kCancelLimitMs = 50.0;
#endif

TEST(Estimator, CancelReturnsWithin50ms) {
  const TransitionSet data = testdata::gaussian_channel(3000, 1.0, 14);
  BackgroundScore job(data, quick(10000000), 4, 0, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(job.ready());
  const auto start = std::chrono::steady_clock::now();
  job.cancel();
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(ms, kCancelLimitMs);
  EXPECT_TRUE(job.get().cancelled);
}

TEST(Estimator, BackgroundRunGivesTheForegroundResult) {
  const TransitionSet data = testdata::gaussian_channel(400, 1.0, 15);
  BackgroundScore job(data, quick(100), 2, 7, 2);
  const MultiSeedResult bg = job.get();
  const MultiSeedResult fg = score_seeds(data, quick(100), 2, 7, 1);
  EXPECT_EQ(bg.mean, fg.mean);
  EXPECT_FALSE(bg.cancelled);
}

TEST(Estimator, DivergenceIsReportedNotScored) {
  const TransitionSet data = testdata::gaussian_channel(500, 2.0, 16);
  EstimatorConfig config = quick(300);
  config.learning_rate = 1e4f;
  const FitResult r = fit_and_score(data, config, 1);
  EXPECT_EQ(r.status, FitStatus::diverged);
  EXPECT_TRUE(std::isnan(r.score));
  EXPECT_NE(r.message.find("non-finite"), std::string::npos);
  const MultiSeedResult m = score_seeds(data, config, 2, 0, 1);
  EXPECT_EQ(m.diverged, 2);
  EXPECT_TRUE(std::isnan(m.mean));
}

TEST(Estimator, BadDataIsAClearError) {
  TransitionSet data = testdata::gaussian_channel(500, 1.0, 17);
  data.s_next(0, 17) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(
      {
        try {
          fit_and_score(data, quick(10), 0);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("transition 17"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  data.s_next(0, 17) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(fit_and_score(data, quick(10), 0), std::invalid_argument);
  // 40 samples leave 4 for validation, below the minimum of 5.
  EXPECT_THROW(fit_and_score(testdata::gaussian_channel(40, 1.0, 1), quick(10), 0),
               std::invalid_argument);
  EXPECT_NO_THROW(fit_and_score(testdata::gaussian_channel(50, 1.0, 1), quick(10), 0));
  EstimatorConfig bad = quick(10);
  bad.train_fraction = 1.0;
  EXPECT_THROW(fit_and_score(data, bad, 0), std::invalid_argument);
}

}  // namespace
}  // namespace mimi
