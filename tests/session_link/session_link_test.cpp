// The GUI's link to its study runner: the participant gates (a person, a simulated participant,
// a held gate, an abort) and a real session reported to a polling render loop on another thread.
#include "app/gui/session_link.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>
#include <variant>

#include "support/run_mimi.h"

namespace mimi {
namespace {

using namespace std::chrono_literals;

// Polls the link, as the render loop does, until the runner waits at `gate` (or 20 s pass).
bool wait_until_waiting(const SessionLink& link, const std::string& gate) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (link.snapshot().waiting_for != gate) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

QuestionnaireAnswers answers(int first, const std::string& strategy) {
  QuestionnaireAnswers a;
  a.likert = {first, 2, 3, 4};
  a.strategy = strategy;
  return a;
}

TEST(SessionLink, ASimulatedParticipantPassesEachGateWithItsPrefill) {
  SessionLink link(0.001);
  EXPECT_TRUE(link.instructions("A"));
  const auto got = link.questionnaire("A", answers(7, "sim"));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->likert[0], 7);
  EXPECT_EQ(got->strategy, "sim");
  EXPECT_EQ(link.snapshot().waiting_for, "");
}

TEST(SessionLink, APersonPassesTheGatesFromTheRenderLoop) {
  SessionLink link;
  bool ready = false;
  std::optional<QuestionnaireAnswers> got;
  std::thread runner([&] {
    ready = link.instructions("B");
    got = link.questionnaire("B", std::nullopt);
  });
  ASSERT_TRUE(wait_until_waiting(link, "instructions"));
  EXPECT_EQ(link.snapshot().gate_phase, "B");
  link.submit(answers(1, "too early"));  // not the questionnaire's turn: ignored
  link.participant_ready();
  ASSERT_TRUE(wait_until_waiting(link, "questionnaire"));
  EXPECT_FALSE(link.snapshot().prefill.has_value());
  link.submit(answers(5, "typed"));
  runner.join();
  EXPECT_TRUE(ready);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->likert[0], 5);
  EXPECT_EQ(got->strategy, "typed");
}

// A rest ends from the render loop (the Start button, the space bar), but not before its shortest
// length; a simulated participant rests at least as long.
TEST(SessionLink, ARestEndsWhenThePersonGoesOnButNotBeforeItsShortestLength) {
  SessionLink link;
  bool rested = false;
  std::thread runner([&] { rested = link.rest(1.0); });
  ASSERT_TRUE(wait_until_waiting(link, "rest"));
  EXPECT_GT(link.snapshot().rest_seconds_left, 0.0);
  link.participant_ready();  // too early: ignored
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(link.snapshot().waiting_for, "rest");
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (link.snapshot().rest_seconds_left > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  link.participant_ready();
  if (!wait_until_waiting(link, "")) link.abort();  // else the runner would wait for ever
  runner.join();
  EXPECT_TRUE(rested);

  SessionLink simulated(0.001);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(simulated.rest(0.2));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 200ms);
  EXPECT_TRUE(SessionLink(0.001).rest(0.0));
}

TEST(SessionLink, AHeldGateWaitsForTheAppWhileTheOthersPassByThemselves) {
  SessionLink link(0.001, "questionnaire");
  std::optional<QuestionnaireAnswers> got;
  std::thread runner([&] {
    EXPECT_TRUE(link.instructions("A"));  // not held: passes by itself
    got = link.questionnaire("A", answers(6, "prefilled"));
  });
  ASSERT_TRUE(wait_until_waiting(link, "questionnaire"));
  std::this_thread::sleep_for(50ms);  // far past the simulated participant's 1 ms
  const LiveView view = link.snapshot();
  EXPECT_EQ(view.waiting_for, "questionnaire");
  ASSERT_TRUE(view.prefill.has_value());
  EXPECT_EQ(view.prefill->strategy, "prefilled");
  link.submit(answers(3, "from the form"));
  runner.join();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->strategy, "from the form");
}

TEST(SessionLink, AbortUnblocksAWaitingGateAndEveryLaterOne) {
  SessionLink link;
  bool ready = true;
  std::thread runner([&] { ready = link.instructions("practice"); });
  ASSERT_TRUE(wait_until_waiting(link, "instructions"));
  link.abort();
  runner.join();
  EXPECT_FALSE(ready);
  EXPECT_FALSE(link.questionnaire("A", answers(4, "")).has_value());
  EXPECT_EQ(link.snapshot().waiting_for, "");
}

// A real (short) session on a runner thread, polled the way the render loop polls it.
TEST(SessionLink, ARunningSessionIsSeenWholeByThePollingLoop) {
  StudyConfig c = default_study_config("cursor");
  c.practice_episodes = 1;
  c.episodes_per_block = 2;
  c.phase_a_interfaces = 1;
  c.phase_b_interfaces = 2;
  c.n_initial = 1;
  c.estimator_steps = 20;
  c.estimator_seeds = 1;
  c.threads = 1;
  c.between_block_seconds = 0;
  SessionSetup setup;
  setup.config = c;
  setup.seed = 11;
  setup.source = {{"kind", "sim"}, {"profile", "adaptive"}};
  const auto path = (testing::scratch_dir("session_link") / "s.sqlite").string();
  CursorSimSource user("adaptive", 0.0, 7);
  auto session = StudySession::create(path, setup, user);
  SessionLink link(0.001);
  link.attach(*session);
  std::thread runner([&] {
    const bool finished = session->run();
    link.ended(finished, "");
  });

  long version = -1;
  std::vector<BlockRecord> blocks;
  bool saw_scene = false, saw_gate = false;
  std::size_t most_arrows = 0;  // the scene's lines: the command's arrow, never the action's
  LiveView view;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (!(view = link.snapshot()).ended && std::chrono::steady_clock::now() < deadline) {
    saw_scene |= !view.scene.items.empty();
    most_arrows = std::max<std::size_t>(
        most_arrows,
        std::count_if(view.scene.items.begin(), view.scene.items.end(), [](const SceneItem& item) {
          return std::holds_alternative<ScenePolyline>(item);
        }));
    saw_gate |= !view.waiting_for.empty();
    link.blocks_if_newer(version, blocks);
    std::this_thread::sleep_for(1ms);
  }
  runner.join();
  ASSERT_TRUE(view.ended);
  EXPECT_TRUE(view.finished);
  EXPECT_EQ(view.progress.stage, SessionStage::kFinished);
  EXPECT_TRUE(saw_scene);
  EXPECT_EQ(most_arrows, 1u);
  EXPECT_TRUE(saw_gate);
  link.blocks_if_newer(version, blocks);
  const auto recorded = session->recorder().blocks();
  ASSERT_EQ(blocks.size(), recorded.size());
  ASSERT_EQ(blocks.size(), 1u + 1 + 2);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    EXPECT_EQ(blocks[i].id, recorded[i].id);
    EXPECT_EQ(blocks[i].mi.has_value(), recorded[i].mi.has_value()) << i;
  }
  EXPECT_FALSE(link.blocks_if_newer(version, blocks));  // nothing newer
}

}  // namespace
}  // namespace mimi
