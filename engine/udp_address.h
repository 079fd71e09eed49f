// IPv4 addresses as the UDP streams take them from a person: "10.0.0.5" or "10.0.0.5:5005".
#pragma once

#include <netinet/in.h>

#include <optional>
#include <string>

namespace mimi {

struct UdpAddress {
  in_addr_t ip = 0;  // network byte order
  int port = 0;      // 0: none given (a sender on any port; a destination's default)
};

// nullopt when text is neither an IPv4 address nor one and a port in 1..65535; 0.0.0.0, which
// names no machine, is refused too.
std::optional<UdpAddress> parse_udp_address(const std::string& text);

// The socket address of a, with default_port when a names none.
sockaddr_in socket_address(const UdpAddress& a, int default_port = 0);

// "10.0.0.5:5005"
std::string address_text(const sockaddr_in& a);

}  // namespace mimi
