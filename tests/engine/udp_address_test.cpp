#include "engine/udp_address.h"

#include <gtest/gtest.h>

namespace mimi {
namespace {

TEST(UdpAddress, ParsesAnAddressWithOrWithoutItsPort) {
  const std::optional<UdpAddress> machine = parse_udp_address("10.0.0.5");
  ASSERT_TRUE(machine);
  EXPECT_EQ(machine->port, 0);
  EXPECT_EQ(address_text(socket_address(*machine, 9870)), "10.0.0.5:9870");
  const std::optional<UdpAddress> program = parse_udp_address("10.0.0.5:5005");
  ASSERT_TRUE(program);
  EXPECT_EQ(program->ip, machine->ip);
  EXPECT_EQ(address_text(socket_address(*program, 9870)), "10.0.0.5:5005");
  EXPECT_TRUE(parse_udp_address("255.255.255.255:1"));
  for (const char* bad :
       {"", "lab-pc", "lab-pc:5005", "10.0.0.5:", "10.0.0.5:0", "10.0.0.5:65536", "10.0.0.5:55x",
        "10.0.0.5: 55", "10.0.0", "0.0.0.0", "0.0.0.0:5005", ":5005", "10.0.0.5:5005:1"})
    EXPECT_FALSE(parse_udp_address(bad)) << bad;
}

}  // namespace
}  // namespace mimi
