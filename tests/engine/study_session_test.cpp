#include "engine/study_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <thread>

#include "engine/offline_eval.h"
#include "engine/recording_lock.h"
#include "engine/session_summary.h"
#include "estimator/dense.h"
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

TEST(PlanBlocks, RestsComeEveryNStudiedBlocksButNotWhereAPhaseEnds) {
  StudyConfig c = short_config();
  const auto plan = plan_blocks(c, "AB");  // practice, A0, A1, B0, B1, B2, B3
  const auto rests = [&](int every) {
    c.rest_every_blocks = every;
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < plan.size(); ++k)
      if (rest_after(c, plan, k)) out.push_back(k);
    return out;
  };
  EXPECT_TRUE(rests(0).empty());
  EXPECT_EQ(rests(1), (std::vector<std::size_t>{1, 3, 4, 5}));
  EXPECT_EQ(rests(2), (std::vector<std::size_t>{4}));  // after the 4th: the 2nd ends phase A
  EXPECT_EQ(rests(3), (std::vector<std::size_t>{3}));
  EXPECT_TRUE(rests(6).empty());  // the 6th ends phase B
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
  // The same split-half figure as mimi eval's, over the same blocks.
  EXPECT_TRUE(std::isfinite(s.reward_split_half));
  EXPECT_DOUBLE_EQ(s.reward_split_half, reward_split_half(recording_blocks(path)).pooled);
}

// Stopped while the worker scored a block, the session has that block's episodes but no score:
// the summary (mimi sessions) still counts its rewards, as mimi eval does.
TEST(StudySession, ABlockStoppedWhileBeingScoredStillCountsInTheSummary) {
  const auto dir = testing::scratch_dir("session_stopped_scoring");
  const std::string path = (dir / "s.sqlite").string();
  CursorSimSource user("adaptive", 0.0, 99);
  auto session = StudySession::create(path, short_setup(), user);
  StudySession* s = session.get();
  session->on_progress = [s](const SessionProgress& p) {
    if (p.stage == SessionStage::kBetweenBlocks && p.block == 2) s->request_abort();
  };
  EXPECT_FALSE(session->run());
  session.reset();
  const Recorder r = Recorder::open(path);
  const std::vector<BlockRecord> blocks = r.blocks();
  ASSERT_EQ(blocks.size(), 3u);  // practice, A 1, A 2
  EXPECT_FALSE(blocks[2].true_reward);
  double sum = 0;
  int n = 0;
  for (const int k : {1, 2})
    for (const EpisodeRecord& e : r.episodes(blocks[k].id, false)) sum += e.true_reward, ++n;
  ASSERT_EQ(n, 6);
  const SessionSummary summary = summarize(r);
  EXPECT_EQ(summary.blocks, 2);
  EXPECT_DOUBLE_EQ(summary.a_true_reward, sum / n);
  // Both rhos are over the scored blocks: one block ranks nothing.
  EXPECT_TRUE(std::isnan(summary.spearman_mi_true));
  EXPECT_TRUE(std::isnan(summary.reward_split_half));
}

// The adaptive user, but one command of the chosen step is finite in double and too large for the
// estimator's float (a decoder's bug on the network stream, say).
class OneHugeCommandSource final : public CommandSource {
 public:
  explicit OneHugeCommandSource(int huge_at) : huge_at_(huge_at) {}
  std::string name() const override { return user_.name(); }
  void begin_episode() override { user_.begin_episode(); }
  Eigen::VectorXd command(const Task& task, const Interface& iface) override {
    Eigen::VectorXd c = user_.command(task, iface);
    if (++calls_ == huge_at_) c << 1e39, 0.0;
    return c;
  }
  void observe(const Task& task, const Eigen::VectorXd& before, const Eigen::VectorXd& command,
               const Eigen::VectorXd& action) override {
    user_.observe(task, before, command, action);
  }
  bool simulated() const override { return true; }

 private:
  CursorSimSource user_{"adaptive", 0.0, 99};
  int huge_at_, calls_ = 0;
};

// A block whose data the estimator cannot take is left unscored, and the session goes on to its
// end: it used to stop at that block, and again at every resume.
TEST(StudySession, ABlockTheEstimatorCannotTakeIsUnscoredAndTheSessionGoesOn) {
  const auto dir = testing::scratch_dir("session_unscorable");
  const std::string path = (dir / "s.sqlite").string();
  OneHugeCommandSource user(/*huge_at=*/100);  // after the practice's 2 episodes, in block 2
  auto session = StudySession::create(path, short_setup(), user);
  ASSERT_TRUE(session->run());
  session.reset();
  const Recorder r = Recorder::open(path);
  const std::vector<BlockRecord> blocks = r.blocks();
  ASSERT_EQ(blocks.size(), 7u);
  EXPECT_FALSE(blocks[1].mi);
  EXPECT_TRUE(blocks[1].true_reward);
  for (std::size_t k = 2; k < blocks.size(); ++k) EXPECT_TRUE(blocks[k].mi) << k;
  std::string why;
  for (const auto& [kind, detail] : r.events())
    if (kind == "block_unscored") why = nlohmann::json::parse(detail)["why"];
  EXPECT_NE(why.find("the block's data cannot be scored: "), std::string::npos) << why;
  EXPECT_NE(why.find("command is NaN or Inf"), std::string::npos) << why;
}

// A device that fails mid-session (a camera unplugged, a driver error).
class FailingSource final : public CommandSource {
 public:
  std::string name() const override { return "failing"; }
  Eigen::VectorXd command(const Task&, const Interface&) override {
    if (++calls_ == 30) throw std::runtime_error("the device stopped answering");
    return Eigen::Vector2d(1.0, 0.0);
  }
  bool simulated() const override { return true; }

 private:
  int calls_ = 0;
};

TEST(StudySession, AnErrorThatStopsTheSessionIsRecordedAndTheSessionStaysResumable) {
  const auto dir = testing::scratch_dir("session_error_event");
  const std::string path = (dir / "s.sqlite").string();
  FailingSource device;
  auto session = StudySession::create(path, short_setup(), device);
  EXPECT_THROW(session->run(), std::runtime_error);
  session.reset();
  const Recorder r = Recorder::open(path);
  EXPECT_EQ(r.session().status, "running");
  const auto events = r.events();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().first, "error");
  EXPECT_EQ(events.back().second, "the device stopped answering");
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
    std::unique_ptr<StudySession> session = std::filesystem::exists(path)
                                                ? StudySession::resume(path, user)
                                                : StudySession::create(path, short_setup(), user);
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
  // The kernels that scored it are noted, for a resume on another CPU to be warned of.
  EXPECT_EQ(recorded_kernels(Recorder::open(path)), dense_kernels().isa);
}

// A run killed (its file still says "running") cannot record that it stopped: its resume does,
// with when the run before last wrote, and whether an error stopped it.
TEST(StudySession, AResumeAfterAKillRecordsTheInterruption) {
  const auto dir = testing::scratch_dir("session_interrupted");
  const std::string path = (dir / "s.sqlite").string();
  const auto run_until = [&](int episodes) {
    CursorSimSource user("adaptive", 0.0, 99);
    auto session = std::filesystem::exists(path) ? StudySession::resume(path, user)
                                                 : StudySession::create(path, short_setup(), user);
    StudySession* s = session.get();
    session->on_progress = [s, episodes](const SessionProgress& p) {
      if (p.episodes_done >= episodes) s->request_abort();
    };
    session->run();
  };
  const auto interruptions = [&] {
    std::vector<std::string> found;
    for (const auto& [kind, detail] : Recorder::open(path).events())
      if (kind == "interrupted") found.push_back(detail);
    return found;
  };
  run_until(2);
  EXPECT_TRUE(interruptions().empty());        // aborted: it said so itself
  Recorder::open(path).set_status("running");  // as a kill leaves it
  run_until(4);
  ASSERT_EQ(interruptions().size(), 1u);
  EXPECT_NE(interruptions()[0].find("without ending the session"), std::string::npos);
  {
    Recorder w = Recorder::open(path);
    w.set_status("running");
    w.add_event("error", "disk full");
  }
  run_until(6);
  ASSERT_EQ(interruptions().size(), 2u);
  EXPECT_NE(interruptions()[1].find("on the error recorded before this"), std::string::npos)
      << interruptions()[1];
}

// One oracle episode a block is 23 steps, 3 validation samples where the estimator needs 5: such a
// block is recorded with its rewards and no score, and the session goes on (it stopped there, and
// every resume stopped again). Phase B's GP, told nothing, goes on proposing initial points.
TEST(StudySession, ABlockTooShortToScoreIsRecordedUnscoredAndTheSessionGoesOn) {
  const auto dir = testing::scratch_dir("session_unscored");
  SessionSetup setup = short_setup();
  setup.config.practice_episodes = 0;
  setup.config.episodes_per_block = 1;
  const auto run = [&](const std::string& path, int stop_after) {
    CursorSimSource oracle("oracle", 0.0, 99);
    auto session = std::filesystem::exists(path) ? StudySession::resume(path, oracle)
                                                 : StudySession::create(path, setup, oracle);
    StudySession* s = session.get();
    session->on_progress = [s, stop_after](const SessionProgress& p) {
      if (p.episodes_done >= stop_after) s->request_abort();
    };
    return session->run();
  };
  const std::string whole = (dir / "whole.sqlite").string();
  ASSERT_TRUE(run(whole, 1000));
  const Recorder r = Recorder::open(whole);
  EXPECT_EQ(r.session().status, "finished");
  const std::vector<BlockRecord> blocks = r.blocks();
  ASSERT_EQ(blocks.size(), 6u);
  for (const BlockRecord& b : blocks) {
    EXPECT_FALSE(b.mi) << b.id;
    EXPECT_FALSE(b.mi_std) << b.id;
    ASSERT_TRUE(b.true_reward) << b.id;
    EXPECT_NEAR(*b.true_reward, -0.0769, 1e-3) << b.id;
    EXPECT_EQ(b.acquisition, b.phase == "A" ? "random" : "initial") << b.id;
  }
  EXPECT_NE(blocks[2].params, blocks[3].params);
  int unscored = 0;
  for (const auto& [kind, detail] : r.events())
    if (kind == "block_unscored") {
      ++unscored;
      EXPECT_NE(detail.find("too few samples"), std::string::npos) << detail;
    }
  EXPECT_EQ(unscored, 6);
  const SessionSummary summary = summarize(r);
  EXPECT_EQ(summary.blocks, 6);
  EXPECT_NEAR(summary.b_true_reward, -0.0769, 1e-3);
  EXPECT_EQ(summary.final_params, std::vector<double>{blocks.back().params[0]});

  // Stopped between two unscored blocks and resumed, it ends as the whole run did.
  const std::string resumed = (dir / "resumed.sqlite").string();
  EXPECT_FALSE(run(resumed, 3));
  EXPECT_TRUE(run(resumed, 1000));
  EXPECT_EQ(testing::recording_text(resumed), testing::recording_text(whole));
}

TEST(StudySession, FinishedRecordingCannotBeResumed) {
  const auto dir = testing::scratch_dir("session_finished");
  const std::string path = (dir / "s.sqlite").string();
  run_whole(path);
  CursorSimSource user("adaptive", 0.0, 99);
  EXPECT_THROW(StudySession::resume(path, user), std::invalid_argument);
}

TEST(StudySession, ARecordingHasOneWriterAtATime) {
  const auto dir = testing::scratch_dir("session_one_writer");
  const std::string path = (dir / "s.sqlite").string();
  CursorSimSource user("adaptive", 0.0, 99), second("adaptive", 0.0, 99);
  {
    auto session = StudySession::create(path, short_setup(), user);
    EXPECT_TRUE(recording_in_use(path));
    try {
      StudySession::resume(path, second);
      FAIL() << "a second writer was let in";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("is in use"), std::string::npos) << e.what();
    }
    session->request_abort();
    EXPECT_FALSE(session->run());
  }
  EXPECT_FALSE(recording_in_use(path));  // released with the session
  EXPECT_TRUE(StudySession::resume(path, second)->run());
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

// A person stand-in: counts the screens it is shown and answers with fixed values.
class ScriptedGate final : public ParticipantGate {
 public:
  std::vector<std::string> instructions_shown, questionnaires_shown;
  std::string abort_at;  // "instructions:B", "questionnaire:A" or "rest": as if aborted there
  StudySession* session = nullptr;
  int rests = 0;
  double rest_min_seconds = -1;
  bool rest(double min_seconds) override {
    ++rests;
    rest_min_seconds = min_seconds;
    if (abort_at == "rest") return session->request_abort(), false;
    return true;
  }
  bool instructions(const std::string& phase) override {
    instructions_shown.push_back(phase);
    if (abort_at == "instructions:" + phase) return session->request_abort(), false;
    return true;
  }
  std::optional<QuestionnaireAnswers> questionnaire(
      const std::string& phase, const std::optional<QuestionnaireAnswers>& prefill) override {
    questionnaires_shown.push_back(phase);
    EXPECT_TRUE(prefill.has_value());  // the simulated user answered first
    if (abort_at == "questionnaire:" + phase) return session->request_abort(), std::nullopt;
    QuestionnaireAnswers a;
    a.likert = {7, 6, 5, 4};
    a.strategy = "typed in the app";
    return a;
  }
};

TEST(StudySession, ParticipantGateShowsEachPhaseAndRecordsItsAnswers) {
  const auto dir = testing::scratch_dir("session_gate");
  CursorSimSource user("adaptive", 0.0, 99);
  auto session = StudySession::create((dir / "s.sqlite").string(), short_setup(), user);
  ScriptedGate gate;
  gate.session = session.get();
  session->set_participant(&gate);
  std::vector<std::string> stages;
  session->on_progress = [&](const SessionProgress& p) {
    if (stages.empty() || stages.back() != stage_name(p.stage))
      stages.push_back(stage_name(p.stage));
  };
  int steps = 0;
  session->on_step = [&](const Task&, const StepRecord&) { ++steps; };
  ASSERT_TRUE(session->run());
  EXPECT_EQ(gate.instructions_shown, (std::vector<std::string>{"practice", "A", "B"}));
  EXPECT_EQ(gate.questionnaires_shown, (std::vector<std::string>{"A", "B"}));
  const auto answers = session->recorder().questionnaires();
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_EQ(answers[0].likert, (std::vector<int>{7, 6, 5, 4}));
  EXPECT_EQ(answers[1].text, "typed in the app");
  EXPECT_EQ(stages.front(), "instructions");
  EXPECT_EQ(stages.back(), "finished");
  EXPECT_NE(std::find(stages.begin(), stages.end(), "between_blocks"), stages.end());
  int recorded_steps = 0;
  for (const BlockRecord& b : session->recorder().blocks())
    for (const EpisodeRecord& e : session->recorder().episodes(b.id, false))
      recorded_steps += e.length;
  EXPECT_EQ(steps, recorded_steps);
}

// The participant rests where the config says; a run resumed from an abort at a rest does not
// rest again for the blocks already done.
TEST(StudySession, RestsAreShownAndRecordedAndNotRepeatedOnResume) {
  const auto dir = testing::scratch_dir("session_rest");
  const std::string path = (dir / "s.sqlite").string();
  SessionSetup setup = short_setup();
  setup.config.rest_every_blocks = 1;
  setup.config.rest_min_seconds = 30;  // for the gate to hold; the scripted one passes at once
  {
    CursorSimSource user("adaptive", 0.0, 99);
    auto session = StudySession::create(path, setup, user);
    ScriptedGate gate;
    gate.session = session.get();
    gate.abort_at = "rest";
    session->set_participant(&gate);
    EXPECT_FALSE(session->run());
    EXPECT_EQ(gate.rests, 1);
    EXPECT_EQ(gate.rest_min_seconds, 30);
  }
  EXPECT_EQ(Recorder::open(path).episode_count(), 2 + 3);  // practice and A0
  CursorSimSource user("adaptive", 0.0, 99);
  auto session = StudySession::resume(path, user);
  ScriptedGate gate;
  gate.session = session.get();
  session->set_participant(&gate);
  ASSERT_TRUE(session->run());
  EXPECT_EQ(gate.rests, 3);  // after B0, B1 and B2; not A0 again
  std::vector<int> after;
  for (const auto& [kind, detail] : session->recorder().events())
    if (kind == "rest") {
      const nlohmann::json j = nlohmann::json::parse(detail);
      EXPECT_GE(j["seconds"].get<double>(), 0.0);
      after.push_back(j["after_block"].get<int>());
    }
  const std::vector<BlockRecord> blocks = session->recorder().blocks();
  EXPECT_EQ(after, (std::vector<int>{blocks[3].id, blocks[4].id, blocks[5].id}));
}

TEST(StudySession, AbortAtAGateKeepsEveryCommittedEpisode) {
  for (const std::string where : {"instructions:B", "questionnaire:A"}) {
    const auto dir = testing::scratch_dir("session_gate_abort");
    const std::string path = (dir / "s.sqlite").string();
    CursorSimSource user("adaptive", 0.0, 99);
    auto session = StudySession::create(path, short_setup(), user);
    ScriptedGate gate;
    gate.session = session.get();
    gate.abort_at = where;
    session->set_participant(&gate);
    EXPECT_FALSE(session->run()) << where;
    session.reset();
    const Recorder r = Recorder::open(path);
    EXPECT_EQ(r.session().status, "aborted") << where;
    EXPECT_EQ(r.episode_count(), 2 + 2 * 3) << where;  // practice and phase A, nothing of B
    // Phase A's answers were in before phase B's instructions; an aborted questionnaire leaves
    // none.
    EXPECT_EQ(r.questionnaires().size(), where == "instructions:B" ? 1u : 0u) << where;
  }
}

TEST(StudySession, PostedEventsAndPausesAreRecorded) {
  const auto dir = testing::scratch_dir("session_events");
  const std::string path = (dir / "s.sqlite").string();
  CursorSimSource user("adaptive", 0.0, 99);
  auto session = StudySession::create(path, short_setup(), user);
  session->post_event("frame_times", "{\"p99_ms\": 17}");
  session->set_paused(true);
  session->set_paused(true);  // no change, no event
  session->set_paused(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(session->run());
  session.reset();
  const Recorder r = Recorder::open(path);
  std::vector<std::string> kinds;
  for (const auto& [kind, detail] : r.events()) kinds.push_back(kind);
  EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "frame_times"), 1);
  EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "pause"), 1);
  EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "resume"), 1);
  // Written with the first episode, but stamped when posted, 20 ms before that episode began.
  const std::string first_start = r.episodes(r.blocks()[0].id, false)[0].started_at;
  for (const EventRecord& e : r.event_records()) {
    if (e.kind == "pause" || e.kind == "frame_times") {
      EXPECT_LT(e.time, first_start) << e.kind;
    }
  }
}

// A pause in the middle of an episode: once resumed the steps come one period apart again. They
// came all at once (one per missed tick, the command held at that moment), pinning the cursor to
// a wall for a 15 s pause.
TEST(StudySession, APausedEpisodeGoesOnAtItsPaceWithoutMakingUpTheMissedSteps) {
  const auto dir = testing::scratch_dir("session_pause_pace");
  SessionSetup setup = short_setup();
  setup.config.step_period_ms = 5;
  setup.paced = true;
  CursorSimSource wanderer("random", 0.0, 99);  // never reaches the target by chance this soon
  auto session = StudySession::create((dir / "s.sqlite").string(), setup, wanderer);
  std::vector<double> wall_times;
  std::thread resumer;
  session->on_step = [&](const Task&, const StepRecord& s) {
    wall_times.push_back(s.wall_time);
    if (s.t == 5) {
      session->set_paused(true);
      resumer = std::thread([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        session->set_paused(false);
      });
    }
    if (s.t == 40) session->request_abort();
  };
  EXPECT_FALSE(session->run());
  resumer.join();
  ASSERT_EQ(wall_times.size(), 41u);
  EXPECT_GT(wall_times[6] - wall_times[5], 0.15);  // the pause
  // A late step (a busy machine) is followed by one short gap at most; a burst is a run of them.
  int run = 0, longest_run = 0;
  for (std::size_t t = 1; t < wall_times.size(); ++t) {
    run = wall_times[t] - wall_times[t - 1] < 0.002 ? run + 1 : 0;
    longest_run = std::max(longest_run, run);
  }
  EXPECT_LE(longest_run, 1) << "steps less than 2 ms apart in a row at a 5 ms step period";
}

// What a pause in an episode posts is in the recording while the pause lasts (it waited for the
// episode's commit, and a kill during a long pause lost the camera's failure and the pause).
TEST(StudySession, WhatAPauseInAnEpisodePostsIsRecordedDuringThePause) {
  const auto dir = testing::scratch_dir("session_pause_events");
  const std::string path = (dir / "s.sqlite").string();
  SessionSetup setup = short_setup();
  setup.config.step_period_ms = 5;
  setup.paced = true;
  CursorSimSource wanderer("random", 0.0, 99);
  auto session = StudySession::create(path, setup, wanderer);
  bool recorded_while_paused = false;
  std::thread watcher;
  session->on_step = [&](const Task&, const StepRecord& s) {
    if (s.t == 5) {
      session->post_event("camera_failed", "{}");
      session->set_paused(true, PausedBy::kCamera);
      watcher = std::thread([&] {
        for (int i = 0; i < 400 && !recorded_while_paused; ++i) {
          int found = 0;
          for (const auto& [kind, detail] : Recorder::open_to_read(path).events())
            found += kind == "camera_failed" || kind == "pause";
          recorded_while_paused = found == 2;
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        session->set_paused(false, PausedBy::kCamera);
      });
    }
    if (s.t == 10) session->request_abort();
  };
  EXPECT_FALSE(session->run());
  watcher.join();
  EXPECT_TRUE(recorded_while_paused);
}

// A simulated user whose device reports the step number with each command.
class ReadingUser final : public CommandSource {
 public:
  std::string name() const override { return "reading"; }
  Eigen::VectorXd command(const Task& task, const Interface& iface) override {
    reading_ = {{"t", task.steps()}};
    return user_.command(task, iface);
  }
  nlohmann::json device_reading() const override { return reading_; }
  bool simulated() const override { return true; }

 private:
  CursorSimSource user_{"adaptive", 0.0, 99};
  nlohmann::json reading_;
};

TEST(StudySession, DeviceReadingsAreRecordedWithTheirSteps) {
  const auto dir = testing::scratch_dir("session_device");
  const std::string path = (dir / "s.sqlite").string();
  ReadingUser user;
  SessionSetup setup = short_setup();
  setup.config.phase_b_interfaces = 0;
  ASSERT_TRUE(StudySession::create(path, setup, user)->run());
  const Recorder r = Recorder::open(path);
  const auto steps = r.episodes(r.blocks().at(1).id, true).at(0).steps;
  ASSERT_FALSE(steps.empty());
  for (const StepRecord& s : steps) EXPECT_EQ(s.device, nlohmann::json({{"t", s.t}}));
}

// A simulated user whose device keeps files beside the recording: at each before_commit() it
// notes how many episodes another reader of the recording sees committed, and how many steps
// the episode being committed has taken.
class SyncingUser final : public CommandSource {
 public:
  explicit SyncingUser(std::string path) : path_(std::move(path)) {}
  std::string name() const override { return "syncing"; }
  void begin_episode() override { steps_ = 0; }
  Eigen::VectorXd command(const Task& task, const Interface& iface) override {
    ++steps_;
    return user_.command(task, iface);
  }
  void before_commit() override {
    committed.push_back(Recorder::open(path_).episode_count());
    steps.push_back(steps_);
  }
  bool simulated() const override { return true; }

  std::vector<int> committed, steps;

 private:
  CursorSimSource user_{"adaptive", 0.0, 99};
  std::string path_;
  int steps_ = 0;
};

TEST(StudySession, TheDeviceSyncsItsFilesBeforeEachEpisodeIsCommitted) {
  const auto dir = testing::scratch_dir("session_before_commit");
  const std::string path = (dir / "s.sqlite").string();
  SyncingUser user(path);
  SessionSetup setup = short_setup();
  setup.config.phase_b_interfaces = 0;
  ASSERT_TRUE(StudySession::create(path, setup, user)->run());
  const Recorder r = Recorder::open(path);
  ASSERT_EQ(static_cast<int>(user.committed.size()), r.episode_count());
  std::vector<int> lengths;
  for (const BlockRecord& b : r.blocks())
    for (const EpisodeRecord& e : r.episodes(b.id, false)) lengths.push_back(e.length);
  for (std::size_t k = 0; k < user.committed.size(); ++k) {
    EXPECT_EQ(user.committed[k], static_cast<int>(k)) << "episode " << k << " committed first";
    EXPECT_EQ(user.steps[k], lengths[k]) << "episode " << k << " not yet over";
  }
}

// A user whose recording is moved away (with its -wal and -shm) before its third episode is
// committed, as by hand in a file manager while the session runs.
class MovedAwayUser final : public CommandSource {
 public:
  explicit MovedAwayUser(std::string path) : path_(std::move(path)) {}
  std::string name() const override { return "moved"; }
  Eigen::VectorXd command(const Task& task, const Interface& iface) override {
    return user_.command(task, iface);
  }
  void before_commit() override {
    if (++commits_ != 3) return;
    for (const char* tail : {"", "-wal", "-shm"})
      if (std::filesystem::exists(path_ + tail))
        std::filesystem::rename(path_ + tail, path_ + ".moved" + tail);
  }
  bool simulated() const override { return true; }

 private:
  CursorSimSource user_{"adaptive", 0.0, 99};
  std::string path_;
  int commits_ = 0;
};

// Nothing guards a recording moved while its session runs, so the session stops before it
// writes more: a second session resuming it under its new name is then its only writer.
TEST(StudySession, ARecordingMovedWhileItsSessionRunsStopsTheSession) {
  const auto dir = testing::scratch_dir("session_moved_away");
  const std::string path = (dir / "s.sqlite").string();
  MovedAwayUser user(path);
  auto session = StudySession::create(path, short_setup(), user);
  try {
    session->run();
    FAIL() << "the session went on";
  } catch (const RecordingWriteError& e) {
    EXPECT_NE(std::string(e.what()).find("was moved or deleted"), std::string::npos) << e.what();
  }
  session.reset();
  const Recorder moved = Recorder::open(path + ".moved");
  EXPECT_EQ(moved.episode_count(), 2);
  EXPECT_EQ(moved.session().status, "running");  // stopped, not finished: resumable
  EXPECT_FALSE(recording_in_use(path + ".moved"));
}

TEST(LatestCommandSource, BeforeCommitRunsTheDevicesHookUntilItIsCleared) {
  LatestCommandSource device("webcam", 4);
  device.before_commit();  // no hook: nothing
  int calls = 0;
  device.set_before_commit([&calls] { ++calls; });
  device.before_commit();
  device.before_commit();
  device.set_before_commit(nullptr);
  device.before_commit();
  EXPECT_EQ(calls, 2);
}

TEST(LatestCommandSource, KeepsTheReadingOfTheCommandTakenAndItsDeviceState) {
  LatestCommandSource device("webcam", 4);
  device.set(Eigen::Vector4d(0.1, 0.2, 0.3, 0.4), {{"frame", 1}});
  const std::unique_ptr<Task> task = make_task("lander");
  const std::unique_ptr<Interface> iface = make_task_interface("lander");
  EXPECT_EQ(device.command(*task, *iface), Eigen::Vector4d(0.1, 0.2, 0.3, 0.4));
  device.set(Eigen::Vector4d(0.5, 0.5, 0.5, 0.5), {{"frame", 2}});
  EXPECT_EQ(device.device_reading(),
            nlohmann::json({{"frame", 1}}));                  // what came with the command taken
  device.set(Eigen::Vector3d(1, 1, 1), {{"frame", 3}});       // wrong size: ignored
  device.set(Eigen::Vector4d(NAN, 0, 0, 0), {{"frame", 4}});  // not finite: ignored
  EXPECT_EQ(device.command(*task, *iface), Eigen::Vector4d(0.5, 0.5, 0.5, 0.5));
  EXPECT_EQ(device.device_reading(), nlohmann::json({{"frame", 2}}));

  EXPECT_TRUE(device.save_state().is_null());
  device.set_device_state({{"range", {1, 2}}});
  LatestCommandSource resumed("webcam", 4);
  resumed.load_state(device.save_state());
  EXPECT_EQ(resumed.save_state(), nlohmann::json({{"range", {1, 2}}}));
}

}  // namespace
}  // namespace mimi
