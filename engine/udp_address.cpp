#include "engine/udp_address.h"

#include <arpa/inet.h>

#include <charconv>

namespace mimi {

std::optional<UdpAddress> parse_udp_address(const std::string& text) {
  const std::size_t colon = text.find(':');
  UdpAddress a;
  if (inet_pton(AF_INET, text.substr(0, colon).c_str(), &a.ip) != 1 || a.ip == INADDR_ANY)
    return std::nullopt;
  if (colon == std::string::npos) return a;
  const char* port = text.data() + colon + 1;
  const char* end = text.data() + text.size();
  int p = 0;
  const auto [stop, error] = std::from_chars(port, end, p);  // digits only: no sign, no space
  if (error != std::errc() || stop != end || p < 1 || p > 65535) return std::nullopt;
  a.port = p;
  return a;
}

sockaddr_in socket_address(const UdpAddress& a, int default_port) {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_addr.s_addr = a.ip;
  s.sin_port = htons(static_cast<std::uint16_t>(a.port ? a.port : default_port));
  return s;
}

std::string address_text(const sockaddr_in& a) {
  char ip[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
  return std::string(ip) + ":" + std::to_string(ntohs(a.sin_port));
}

}  // namespace mimi
