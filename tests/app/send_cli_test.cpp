// mimi send: a recording's commands streamed over UDP, read back as the study's stream reads them.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "engine/recorder.h"
#include "engine/udp_command_stream.h"
#include "support/loopback_udp.h"
#include "support/recording_damage.h"
#include "support/run_mimi.h"
#include "support/short_session.h"

namespace mimi {
namespace {

using testing::CommandResult;
using testing::LoopbackUdpSocket;
using testing::run_mimi;
using testing::scratch_dir;

TEST(SendCli, StreamsTheRecordedCommandsInOrderAtTheStepPeriod) {
  const auto dir = scratch_dir("send_cli");
  const std::string recording = testing::simulate_short_session(dir, "s", 3);
  const Recorder recorder = Recorder::open(recording);
  // Episodes 2 and 3: phase A's first block (the practice block has one episode).
  std::vector<Eigen::VectorXd> recorded;
  for (const EpisodeRecord& e : recorder.episodes(recorder.blocks().at(1).id, true))
    if (e.index < 2)
      for (const StepRecord& s : e.steps) recorded.push_back(s.command);

  const LoopbackUdpSocket receiver;
  CommandResult sent;
  std::thread sender([&] {
    sent = run_mimi("send " + recording + " --to " + receiver.address() +
                    " --episodes 2-3 --period-ms 2 --json");
  });
  std::vector<Eigen::VectorXd> received;
  while (const std::optional<std::string> datagram = receiver.receive(5000))
    if (received.push_back(*parse_command_datagram(*datagram, 2));
        received.size() == recorded.size())
      break;
  sender.join();
  ASSERT_EQ(sent.status, 0) << sent.err;
  ASSERT_EQ(received.size(), recorded.size());
  for (std::size_t i = 0; i < recorded.size(); ++i)
    EXPECT_EQ(received[i], recorded[i]) << "datagram " << i + 1;  // exactly, digit for digit
  const nlohmann::json report = nlohmann::json::parse(sent.out);
  EXPECT_EQ(report["to"], receiver.address());
  EXPECT_EQ(report["episodes"], 2);
  EXPECT_EQ(report["datagrams"], recorded.size());
  EXPECT_EQ(report["period_ms"], 2);
  // Paced: the last datagram leaves (n - 1) periods after the first.
  EXPECT_GE(report["seconds"].get<double>(), 0.002 * (recorded.size() - 1));
  EXPECT_NE(sent.err.find("one every 2 ms"), std::string::npos) << sent.err;
}

TEST(SendCli, TheRecordingsStepPeriodIsTheDefault) {
  const auto dir = scratch_dir("send_cli_period");
  const std::string recording = testing::simulate_short_session(dir, "s", 3);
  const LoopbackUdpSocket receiver;
  const CommandResult r =
      run_mimi("send " + recording + " --to " + receiver.address() + " --episodes 1 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["period_ms"], 75);  // the cursor study's
}

// A damaged step row (edited by hand) costs its episode, said on stderr and in the report; the
// other episodes are sent. It was an error that sent nothing.
TEST(SendCli, ADamagedEpisodeIsSkippedAndTheOthersAreSent) {
  const auto dir = scratch_dir("send_cli_damaged");
  const std::string recording = testing::simulate_short_session(dir, "s", 3);
  ASSERT_EQ(testing::exec_sql(recording,
                              "UPDATE steps SET state = '[0.5, 0' || char(2) || ']' WHERE t = 3 "
                              "AND episode_id = (SELECT id FROM episodes ORDER BY id LIMIT 1 "
                              "OFFSET 2)"),
            1);
  long steps = 0;
  {
    const Recorder recorder = Recorder::open(recording);
    for (const EpisodeRecord& e : recorder.episodes(recorder.blocks().at(1).id, false))
      if (e.index == 0) steps += e.length;  // episode 2
    for (const EpisodeRecord& e : recorder.episodes(recorder.blocks().at(2).id, false))
      if (e.index == 0) steps += e.length;  // episode 5
  }
  const LoopbackUdpSocket receiver;
  const CommandResult r = run_mimi("send " + recording + " --to " + receiver.address() +
                                   " --episodes 2,3,5 --period-ms 0 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["episodes"], 2);
  ASSERT_EQ(report["damaged_episodes"].size(), 1u);
  EXPECT_EQ(report["damaged_episodes"][0]["episode"], 3);
  EXPECT_EQ(report["datagrams"], steps);
  EXPECT_NE(r.err.find("cannot be sent"), std::string::npos) << r.err;
}

TEST(SendCli, BadInputIsOneLineAndStatusTwo) {
  const auto dir = scratch_dir("send_cli_bad");
  const std::string recording = testing::simulate_short_session(dir, "s", 3);
  std::ofstream(dir / "not.sqlite") << "not a recording";
  for (const std::string& args :
       {"send " + (dir / "missing.sqlite").string(), "send " + (dir / "not.sqlite").string(),
        "send " + recording + " --to lab-pc:9870", "send " + recording + " --to 127.0.0.1:99999",
        "send " + recording + " --episodes 0", "send " + recording + " --episodes 99",
        "send " + recording + " --period-ms -1", std::string("send")}) {
    const CommandResult r = run_mimi(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

}  // namespace
}  // namespace mimi
