#include "engine/study_session.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/recording_text.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

// A short cursor protocol that still scores real blocks.
StudyConfig short_config() {
  StudyConfig c = default_study_config("cursor");
  c.practice_episodes = 2;
  c.episodes_per_block = 3;
  c.phase_a_interfaces = 2;
  c.phase_b_interfaces = 4;
  c.n_initial = 2;
  c.estimator_steps = 60;
  c.estimator_seeds = 2;
  c.threads = 2;
  return c;
}

SessionSetup short_setup(int participant = 0) {
  SessionSetup s;
  s.config = short_config();
  s.seed = 5;
  s.participant = participant;
  s.source = {{"kind", "sim"}, {"profile", "adaptive"}};
  return s;
}

std::string run_whole(const std::string& path, int participant = 0) {
  CursorSimSource user("adaptive", 0.0, 99);
  auto session = StudySession::create(path, short_setup(participant), user);
  EXPECT_TRUE(session->run());
  return testing::recording_text(path);
}

TEST(PlanBlocks, PracticeThenPhasesInOrder) {
  const auto plan = plan_blocks(short_config(), "BA");
  ASSERT_EQ(plan.size(), 1u + 4 + 2);
  EXPECT_EQ(plan[0].phase, "practice");
  EXPECT_EQ(plan[0].episodes, 2);
  EXPECT_EQ(plan[1].phase, "B");
  EXPECT_EQ(plan[4].phase_index, 3);
  EXPECT_EQ(plan[5].phase, "A");
  EXPECT_EQ(plan[6].episodes, 3);
}

TEST(StudySession, CompleteSessionIsRecorded) {
  const auto dir = testing::scratch_dir("session_complete");
  const std::string path = (dir / "s.sqlite").string();
  run_whole(path);
  const Recorder r = Recorder::open(path);
  EXPECT_EQ(r.session().status, "finished");
  EXPECT_EQ(r.session().phase_order, "AB");
  const auto blocks = r.blocks();
  ASSERT_EQ(blocks.size(), 7u);
  EXPECT_EQ(blocks[0].acquisition, "fixed");
  EXPECT_EQ(blocks[1].acquisition, "random");
  EXPECT_EQ(blocks[3].acquisition, "initial");
  EXPECT_EQ(blocks[4].acquisition, "initial");
  EXPECT_NE(blocks[5].acquisition, "initial");  // the GP's turn
  EXPECT_TRUE(blocks[5].predicted_mean.has_value());
  for (std::size_t i = 1; i < blocks.size(); ++i) {
    ASSERT_TRUE(blocks[i].mi.has_value()) << i;
    EXPECT_TRUE(std::isfinite(*blocks[i].mi));
    EXPECT_EQ(r.episodes(blocks[i].id, false).size(), 3u);
  }
  EXPECT_FALSE(blocks[0].mi.has_value());  // practice is not scored
  const auto questionnaires = r.questionnaires();
  ASSERT_EQ(questionnaires.size(), 2u);
  EXPECT_EQ(questionnaires[0].likert.size(), 4u);
  EXPECT_FALSE(questionnaires[0].text.empty());

  const SessionSummary s = summarize(r);
  EXPECT_EQ(s.blocks, 6);
  EXPECT_EQ(s.episodes, 2 + 6 * 3);
  EXPECT_EQ(s.final_params, std::vector<double>{blocks[6].params[0]});
  EXPECT_TRUE(s.finished);
}

TEST(StudySession, OddParticipantStartsWithPhaseB) {
  const auto dir = testing::scratch_dir("session_order");
  const std::string path = (dir / "s.sqlite").string();
  run_whole(path, 3);
  const auto blocks = Recorder::open(path).blocks();
  EXPECT_EQ(blocks[1].phase, "B");
  EXPECT_EQ(blocks.back().phase, "A");
}

TEST(StudySession, SameSeedSameRecording) {
  const auto dir = testing::scratch_dir("session_determinism");
  EXPECT_EQ(run_whole((dir / "a.sqlite").string()), run_whole((dir / "b.sqlite").string()));
}

TEST(StudySession, ResumeAfterAbortEndsLikeAnUninterruptedRun) {
  const auto dir = testing::scratch_dir("session_resume");
  const std::string whole = run_whole((dir / "whole.sqlite").string());
  // Abort at several points, resuming each time, until the session finishes.
  const std::string path = (dir / "resumed.sqlite").string();
  for (int stop_after : {1, 4, 9, 13}) {
    CursorSimSource user("adaptive", 0.0, 99);
    std::unique_ptr<StudySession> session =
        std::filesystem::exists(path) ? StudySession::resume(path, user) : StudySession::create(path, short_setup(), user);
    StudySession* s = session.get();
    session->on_progress = [s, stop_after](const SessionProgress& p) {
      if (p.episodes_done >= stop_after) s->request_abort();
    };
    EXPECT_FALSE(session->run());
  }
  CursorSimSource user("adaptive", 0.0, 99);
  EXPECT_TRUE(StudySession::resume(path, user)->run());
  std::string resumed = testing::recording_text(path);
  EXPECT_EQ(resumed, whole);
  EXPECT_GE(Recorder::open(path).events().size(), 6u);  // start, aborts, resumes, finish
}

TEST(StudySession, FinishedRecordingCannotBeResumed) {
  const auto dir = testing::scratch_dir("session_finished");
  const std::string path = (dir / "s.sqlite").string();
  run_whole(path);
  CursorSimSource user("adaptive", 0.0, 99);
  EXPECT_THROW(StudySession::resume(path, user), std::invalid_argument);
}

TEST(StudySession, LanderSessionRuns) {
  const auto dir = testing::scratch_dir("session_lander");
  const std::string path = (dir / "s.sqlite").string();
  SessionSetup setup;
  setup.config = default_study_config("lander");
  setup.config.practice_episodes = 1;
  setup.config.episodes_per_block = 1;
  setup.config.phase_a_interfaces = 1;
  setup.config.phase_b_interfaces = 2;
  setup.config.n_initial = 1;
  setup.config.estimator_steps = 30;
  setup.config.estimator_seeds = 1;
  LanderSimSource user("pilot", 4);
  auto session = StudySession::create(path, setup, user);
  ASSERT_TRUE(session->run());
  const SessionSummary s = summarize(session->recorder());
  EXPECT_EQ(s.blocks, 3);
  EXPECT_EQ(s.final_params.size(), 8u);
}

}  // namespace
}  // namespace mimi
