#include "engine/udp_state_stream.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

#include "support/loopback_udp.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

using testing::LoopbackUdpSocket;

Eigen::VectorXd vector_of(const nlohmann::json& j) {
  const std::vector<double> v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Practice, one phase-A and one phase-B block of two episodes each.
SessionSetup tiny_setup() {
  SessionSetup setup;
  setup.config = default_study_config("cursor");
  setup.config.practice_episodes = 1;
  setup.config.episodes_per_block = 2;
  setup.config.phase_a_interfaces = 1;
  setup.config.phase_b_interfaces = 1;
  setup.config.n_initial = 1;
  setup.config.estimator_steps = 50;
  setup.config.estimator_seeds = 1;
  // Paced at 1 ms a step, so that the receiver keeps up (a datagram the socket has no room for is
  // lost, as UDP's are).
  setup.config.step_period_ms = 1;
  setup.config.between_block_seconds = 0.05;
  setup.paced = true;
  setup.seed = 3;
  setup.source = {{"kind", "sim"}, {"profile", "adaptive"}};
  return setup;
}

TEST(UdpStateStream, StreamsEveryStepStageAndBlockAsTheRecordingHasThem) {
  const auto dir = testing::scratch_dir("udp_state_stream");
  const std::string path = (dir / "s.sqlite").string();
  CursorSimSource user("adaptive", 0.0, 7);
  auto session = StudySession::create(path, tiny_setup(), user);
  int earlier_steps = 0;  // a callback set before attach still runs
  session->on_step = [&](const Task&, const StepRecord&) { ++earlier_steps; };

  const LoopbackUdpSocket receiver;
  UdpStateStream stream(receiver.address());
  EXPECT_EQ(stream.address(), receiver.address());
  stream.attach(*session);
  std::vector<nlohmann::json> messages;
  std::thread runner([&] { EXPECT_TRUE(session->run()); });
  while (const std::optional<std::string> datagram = receiver.receive(5000)) {
    messages.push_back(nlohmann::json::parse(*datagram));
    if (messages.back()["stage"] == "finished") break;
  }
  runner.join();
  session.reset();

  const Recorder r = Recorder::open(path);
  std::vector<StepRecord> steps;
  std::vector<EpisodeRecord> episodes;
  for (const BlockRecord& b : r.blocks())
    for (EpisodeRecord& e : r.episodes(b.id, true)) episodes.push_back(std::move(e));
  for (const EpisodeRecord& e : episodes) steps.insert(steps.end(), e.steps.begin(), e.steps.end());
  EXPECT_EQ(earlier_steps, static_cast<int>(steps.size()));
  EXPECT_EQ(stream.sent(), static_cast<long>(messages.size()));
  EXPECT_EQ(stream.failed(), 0);

  std::size_t step = 0;
  std::vector<std::string> stages;
  int scored_blocks = 0, ended_episodes = 0;
  for (const nlohmann::json& m : messages) {
    if (m["kind"] == "episode") {
      const EpisodeRecord& e = episodes.at(m["episode"].get<int>() - 1);
      EXPECT_EQ(m["length"], e.length);
      EXPECT_EQ(m["success"], e.success);
      EXPECT_EQ(m["true_reward"].get<double>(), e.true_reward);
      EXPECT_EQ(m["episode"], ++ended_episodes);  // each once, in order
    }
    if (m["kind"] == "stage")
      stages.push_back(m["stage"].get<std::string>() + " " + m["phase"].get<std::string>() +
                       " block " + std::to_string(m["block"].get<int>()) + " episode " +
                       std::to_string(m["episode"].get<int>()));
    if (m["kind"] == "block" && !m["mi"].is_null()) {
      EXPECT_EQ(m["mi"].get<double>(), *r.blocks().at(m["block"].get<int>() - 1).mi);
      ++scored_blocks;
    }
    if (m["kind"] != "step") continue;
    ASSERT_LT(step, steps.size());
    const StepRecord& s = steps[step++];
    EXPECT_EQ(m["t"], s.t);
    EXPECT_EQ(m["wall_time"].get<double>(), s.wall_time);
    EXPECT_EQ(vector_of(m["state"]), s.state);  // exactly
    EXPECT_EQ(vector_of(m["command"]), s.command);
    EXPECT_EQ(vector_of(m["action"]), s.action);
    const EpisodeRecord& e = episodes.at(m["episode"].get<int>() - 1);
    EXPECT_EQ(vector_of(m["goal"]), e.goal);
    const bool last = s.t + 1 == e.length;
    EXPECT_EQ(m["done"], last);
    if (last) {
      EXPECT_EQ(vector_of(m["next_state"]), e.final_state);
      EXPECT_EQ(m["success"], e.success);
    }
  }
  EXPECT_EQ(step, steps.size());
  EXPECT_EQ(ended_episodes, static_cast<int>(episodes.size()));
  EXPECT_EQ(scored_blocks, 2);  // phase A's block and phase B's
  // Each stage as it comes, and only stages that come: no episode after a block's last (there was
  // "episode A block 2 episode 4" before the scoring), no questionnaire after the practice.
  EXPECT_EQ(stages, (std::vector<std::string>{
                        "episode practice block 1 episode 1", "episode A block 2 episode 2",
                        "episode A block 2 episode 3", "between_blocks A block 2 episode 4",
                        "questionnaire A block 2 episode 4", "episode B block 3 episode 4",
                        "episode B block 3 episode 5", "between_blocks B block 3 episode 6",
                        "questionnaire B block 3 episode 6", "finished B block 3 episode 6"}));
}

TEST(UdpStateStream, WhatTheNetworkRefusesIsCountedAndTheSessionGoesOn) {
  const auto dir = testing::scratch_dir("udp_state_stream_refused");
  CursorSimSource user("adaptive", 0.0, 7);
  auto session = StudySession::create((dir / "s.sqlite").string(), tiny_setup(), user);
  UdpStateStream stream("255.255.255.255:9871");  // broadcast, which a socket must ask for
  stream.attach(*session);
  EXPECT_TRUE(session->run());
  EXPECT_EQ(stream.sent(), 0);
  EXPECT_GT(stream.failed(), 20);
}

TEST(UdpStateStream, AnAddressThatIsNotOneIsOneClearError) {
  for (const char* bad : {"127.0.0.1", "lab-pc:9871", "127.0.0.1:0", "127.0.0.1:70000", ""}) {
    try {
      UdpStateStream stream(bad);
      FAIL() << "took " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "cannot stream the session to '" + std::string(bad) +
                                           "': not an IPv4 address and port (such as "
                                           "127.0.0.1:9871)");
    }
  }
}

}  // namespace
}  // namespace mimi
