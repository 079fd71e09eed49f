// A UDP socket on the loopback for the command stream's tests: bound to a free port at once (so it
// can hold a port, or name one that was free), and sending to the port it was given on 127.0.0.1,
// as a decoder does. Another address of 127/8 (127.0.0.2) stands in for another machine.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <optional>
#include <string>

namespace mimi::testing {

class LoopbackUdpSocket {
 public:
  explicit LoopbackUdpSocket(int to_port = 0, const char* ip = "127.0.0.1")
      : ip_(ip), to_(loopback("127.0.0.1", to_port)) {
    sockaddr_in self = loopback(ip, 0);
    ::bind(fd_, reinterpret_cast<const sockaddr*>(&self), sizeof self);
    socklen_t len = sizeof self;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&self), &len);
    port_ = ntohs(self.sin_port);
  }
  ~LoopbackUdpSocket() { ::close(fd_); }
  LoopbackUdpSocket(const LoopbackUdpSocket&) = delete;
  LoopbackUdpSocket& operator=(const LoopbackUdpSocket&) = delete;

  int port() const { return port_; }
  std::string address() const { return ip_ + ":" + std::to_string(port_); }
  void send(const std::string& text) const { send_to(to_, text); }
  void send_to_port(int port, const std::string& text) const {
    send_to(loopback("127.0.0.1", port), text);
  }
  // The next datagram that comes to this socket, or nullopt after timeout_ms without one.
  std::optional<std::string> receive(int timeout_ms) const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) return std::nullopt;
    return std::string(buffer, static_cast<std::size_t>(n));
  }

 private:
  void send_to(const sockaddr_in& to, const std::string& text) const {
    ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  static sockaddr_in loopback(const char* ip, int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, ip, &a.sin_addr);
    return a;
  }
  int fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  std::string ip_;
  sockaddr_in to_;
  int port_ = 0;
};

}  // namespace mimi::testing
