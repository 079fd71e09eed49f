#include "engine/udp_command_stream.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "engine/interface.h"
#include "engine/task.h"
#include "support/loopback_udp.h"
#include "support/mutations.h"

namespace mimi {
namespace {

TEST(UdpCommandDatagram, ParsesTextAndJsonCommandsOfTheTasksSize) {
  EXPECT_EQ(*parse_command_datagram("0.5 -0.25", 2), Eigen::Vector2d(0.5, -0.25));
  EXPECT_EQ(*parse_command_datagram(" 1,2 , 3\t4\n", 4), Eigen::Vector4d(1, 2, 3, 4));
  EXPECT_EQ(*parse_command_datagram("[0.5, -2e-1]", 2), Eigen::Vector2d(0.5, -0.2));
  EXPECT_EQ(*parse_command_datagram("1e3 -0", 2), Eigen::Vector2d(1000, 0));
  EXPECT_EQ(*parse_command_datagram("-1e6 +.5", 2), Eigen::Vector2d(-1e6, 0.5));
  for (const char* bad : {"", "0.5", "0.5 0.5 0.5", "0.5 x", "0.5x 1", "nan 1", "1 inf",
                          "[1, \"2\"]", "[1, 2", "{\"x\": 1}", "1 2 # comment",
                          // Hex and words strtod reads; values no command has (1e308 is Inf in
                          // the estimator's float).
                          "0x1 0", "1 infinity", "1e308 0", "[1e308, 0]", "0 -2e6"})
    EXPECT_FALSE(parse_command_datagram(bad, 2).has_value()) << bad;
  EXPECT_FALSE(parse_command_datagram(std::string("1 \0 2", 5), 2).has_value());
}

using testing::LoopbackUdpSocket;

// Waits (at most 5 s) until the stream has taken `received` commands, ignored `ignored` that were
// not commands and `foreign` from other senders than the one named.
bool wait_for(const UdpCommandStream& s, long received, long ignored, long foreign = 0) {
  for (int i = 0; i < 500; ++i) {
    const UdpStreamStatus st = s.status();
    if (st.received == received && st.ignored == ignored && st.foreign == foreign) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(UdpCommandStream, FeedsTheNewestCommandAndCountsWhatItIgnores) {
  LatestCommandSource feed("udp", 2);
  UdpStreamSettings settings;
  settings.port = 0;
  UdpCommandStream stream(settings, 2, feed);
  ASSERT_GT(stream.port(), 0);
  EXPECT_EQ(stream.address(), "127.0.0.1:" + std::to_string(stream.port()));
  EXPECT_EQ(stream.status().seconds_since_last, -1);

  const LoopbackUdpSocket sender(stream.port());
  const std::unique_ptr<Task> cursor = make_task("cursor");
  const Task& task = *cursor;
  const RotationInterface iface;
  sender.send("0.6 0.8");
  ASSERT_TRUE(wait_for(stream, 1, 0));
  EXPECT_EQ(feed.command(task, iface), Eigen::Vector2d(0.6, 0.8));
  EXPECT_EQ(feed.device_reading()["datagram"], 1);
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  EXPECT_NEAR(feed.device_reading()["received_at"].get<double>(), now, 5.0);
  EXPECT_GE(stream.status().seconds_since_last, 0);

  EXPECT_EQ(stream.status().beyond_unit, 0);
  sender.send("0.6 0.8 1.0");  // the lander's size, not the cursor's
  sender.send(std::string(5000, '1'));
  sender.send("[-1, 0]");
  ASSERT_TRUE(wait_for(stream, 2, 2));
  EXPECT_EQ(feed.command(task, iface), Eigen::Vector2d(-1, 0));
  EXPECT_EQ(feed.device_reading()["datagram"], 2);
  EXPECT_NE(stream.status().last_problem.find("over 4096 bytes is not a command"),
            std::string::npos);
  sender.send("left\n");
  ASSERT_TRUE(wait_for(stream, 2, 3));
  EXPECT_EQ(stream.status().last_problem, "'left' is not 2 decimal numbers of at most 1e6");
  EXPECT_EQ(stream.status().first_problem, "'0.6 0.8 1.0' is not 2 decimal numbers of at most 1e6");
  EXPECT_EQ(feed.command(task, iface), Eigen::Vector2d(-1, 0));  // the last command holds
  // A command beyond [-1, 1] is a command, and counted (the lander's dashboard warns of it).
  sender.send("1.5 0");
  ASSERT_TRUE(wait_for(stream, 3, 3));
  EXPECT_EQ(feed.command(task, iface), Eigen::Vector2d(1.5, 0));
  EXPECT_EQ(stream.status().beyond_unit, 1);
}

TEST(UdpCommandStream, TwoSendersAtOnceAreReportedAndANewPortAloneIsNot) {
  LatestCommandSource feed("udp", 2);
  UdpStreamSettings settings;
  settings.port = 0;
  UdpCommandStream stream(settings, 2, feed);
  {
    const LoopbackUdpSocket once(stream.port());  // a socket per datagram, as a shell's /dev/udp
    once.send("1 0");
    ASSERT_TRUE(wait_for(stream, 1, 0));
  }
  const LoopbackUdpSocket first(stream.port()), second(stream.port());
  first.send("1 0");
  ASSERT_TRUE(wait_for(stream, 2, 0));
  EXPECT_EQ(stream.status().sender, first.address());
  EXPECT_EQ(stream.status().interleaved, 0);
  second.send("0 1");  // a restarted decoder, so far
  ASSERT_TRUE(wait_for(stream, 3, 0));
  EXPECT_EQ(stream.status().interleaved, 0);
  first.send("1 0");  // the first comes back: two programs stream at once
  ASSERT_TRUE(wait_for(stream, 4, 0));
  EXPECT_EQ(stream.status().interleaved, 1);
  EXPECT_EQ(stream.status().interleaving, first.address() + " and " + second.address());
  EXPECT_EQ(feed.command(*make_task("cursor"), RotationInterface()), Eigen::Vector2d(1, 0));
}

TEST(UdpCommandStream, TakesCommandsFromTheOneSenderNamedAlone) {
  LatestCommandSource feed("udp", 2);
  UdpStreamSettings settings;
  settings.port = 0;
  settings.from = "127.0.0.2";  // the decoder's machine
  UdpCommandStream stream(settings, 2, feed);
  EXPECT_EQ(stream.only_from(), "127.0.0.2");
  const LoopbackUdpSocket decoder(stream.port(), "127.0.0.2"), other(stream.port());
  decoder.send("1 0");
  ASSERT_TRUE(wait_for(stream, 1, 0, 0));
  other.send("0 1");
  other.send("not even a command");
  ASSERT_TRUE(wait_for(stream, 1, 0, 2));
  EXPECT_EQ(stream.status().foreign_sender, other.address());
  EXPECT_EQ(stream.status().ignored, 0);  // a stranger's datagrams are not read
  EXPECT_EQ(stream.status().interleaved, 0);
  const LoopbackUdpSocket restarted(stream.port(), "127.0.0.2");  // any port of that machine
  restarted.send("-1 0");
  ASSERT_TRUE(wait_for(stream, 2, 0, 2));
  EXPECT_EQ(feed.command(*make_task("cursor"), RotationInterface()), Eigen::Vector2d(-1, 0));

  // An address and a port: one program alone, though others run on its machine.
  settings.from = decoder.address();
  UdpCommandStream one_program(settings, 2, feed);
  LoopbackUdpSocket(one_program.port(), "127.0.0.2").send("0 -1");
  ASSERT_TRUE(wait_for(one_program, 0, 0, 1));
  LoopbackUdpSocket(one_program.port()).send("0 -1");  // 127.0.0.1 rather than the decoder's
  ASSERT_TRUE(wait_for(one_program, 0, 0, 2));
  decoder.send_to_port(one_program.port(), "0 -1");
  ASSERT_TRUE(wait_for(one_program, 1, 0, 2));
}

TEST(UdpCommandStream, CountsCommandsASecond) {
  LatestCommandSource feed("udp", 2);
  UdpStreamSettings settings;
  settings.port = 0;
  UdpCommandStream stream(settings, 2, feed);
  const LoopbackUdpSocket sender(stream.port());
  for (int i = 0; i < 30; ++i) {  // 25 a second for 1.2 s
    sender.send("1 0");
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  ASSERT_TRUE(wait_for(stream, 30, 0));
  // Receive times, not send times: a slow machine bunches or spreads them, hence the wide bounds.
  EXPECT_GT(stream.status().per_second, 5);
  EXPECT_LT(stream.status().per_second, 50);
}

TEST(UdpCommandStream, AnAddressItCannotListenOnIsOneClearError) {
  LatestCommandSource feed("udp", 2);
  UdpStreamSettings settings;
  settings.port = 0;
  const UdpCommandStream first(settings, 2, feed);
  settings.port = first.port();
  try {
    const UdpCommandStream second(settings, 2, feed);  // another session has the port
    FAIL() << "a second stream listened on the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot listen for commands on " + first.address() + ": Address already in use");
  }
  settings.host = "lab-pc";
  EXPECT_THROW(UdpCommandStream(settings, 2, feed), std::runtime_error);
  settings.host = "127.0.0.1";
  settings.port = 70000;
  EXPECT_THROW(UdpCommandStream(settings, 2, feed), std::runtime_error);
  settings.port = 0;
  for (const char* bad : {"lab-pc", "10.0.0.5:", "10.0.0.5:0", "10.0.0.5:70000", "10.0.0.5:55x",
                          "0.0.0.0", ":5005"}) {
    settings.from = bad;
    try {
      const UdpCommandStream stream(settings, 2, feed);
      FAIL() << "took " << bad << " for a sender";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "cannot take commands from '" + std::string(bad) +
                                           "' alone: not an IPv4 address, or address and port "
                                           "(such as 10.0.0.5 or 10.0.0.5:5005)");
    }
  }
}

TEST(UdpCommandStream, SettingsRoundTripThroughTheSourceDescription) {
  UdpStreamSettings s;
  s.host = "0.0.0.0";
  s.port = 12345;
  s.from = "10.0.0.5";
  const UdpStreamSettings back = UdpStreamSettings::from_json(s.to_json());
  EXPECT_EQ(back.host, "0.0.0.0");
  EXPECT_EQ(back.port, 12345);
  EXPECT_EQ(back.from, "10.0.0.5");
  EXPECT_EQ(UdpStreamSettings::from_json(nlohmann::json::object()).from, "");  // an older recording
  EXPECT_EQ(UdpStreamSettings::from_json(nlohmann::json::object()).port, 9870);
}

// What a noisy network or a wrong sender delivers: never an exception, and a command only when
// the datagram is the task's number of finite numbers.
TEST(UdpCommandDatagram, DamagedDatagramsAreIgnoredOrGiveFiniteCommands) {
  int taken = 0;
  for (const std::string good : {"0.5 -0.25 1 0", "[0.5, -0.25, 1, 0]", " 1,2 , 3\t4\n"}) {
    for (const std::string& datagram : testing::damaged_copies(good, 400, 21)) {
      std::optional<Eigen::VectorXd> command;
      ASSERT_NO_THROW(command = parse_command_datagram(datagram, 4)) << datagram;
      if (!command) continue;
      ++taken;
      EXPECT_EQ(command->size(), 4) << datagram;
      EXPECT_TRUE(command->allFinite()) << datagram;
    }
  }
  EXPECT_GT(taken, 50);  // a changed digit is still a command
}

}  // namespace
}  // namespace mimi
