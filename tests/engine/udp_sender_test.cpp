#include "engine/udp_sender.h"

#include <gtest/gtest.h>

#include <cerrno>

#include "engine/udp_address.h"
#include "support/loopback_udp.h"

namespace mimi {
namespace {

TEST(UdpSender, SendsEachDatagramWholeAndReportsWhatTheNetworkRefuses) {
  const testing::LoopbackUdpSocket receiver;
  const UdpSender sender(socket_address(*parse_udp_address(receiver.address())));
  EXPECT_EQ(sender.address(), receiver.address());
  EXPECT_EQ(sender.send("0.25 -1", true), 0);
  EXPECT_EQ(sender.send("{\"kind\": \"step\"}", false), 0);
  EXPECT_EQ(receiver.receive(1000), "0.25 -1");
  EXPECT_EQ(receiver.receive(1000), "{\"kind\": \"step\"}");
  // Broadcast needs SO_BROADCAST, which a sender to one address does not ask for.
  const UdpSender broadcast(socket_address(*parse_udp_address("255.255.255.255:9")));
  EXPECT_EQ(broadcast.send("x", false), EACCES);
}

}  // namespace
}  // namespace mimi
