// A UDP socket on 127.0.0.1 for the command stream's tests: bound to a free port at once (so it can
// hold a port, or name one that was free), and sending to the port it was given, as a decoder does.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace mimi::testing {

class LoopbackUdpSocket {
 public:
  explicit LoopbackUdpSocket(int to_port = 0) : to_(loopback(to_port)) {
    sockaddr_in self = loopback(0);
    ::bind(fd_, reinterpret_cast<const sockaddr*>(&self), sizeof self);
    socklen_t len = sizeof self;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&self), &len);
    port_ = ntohs(self.sin_port);
  }
  ~LoopbackUdpSocket() { ::close(fd_); }
  LoopbackUdpSocket(const LoopbackUdpSocket&) = delete;
  LoopbackUdpSocket& operator=(const LoopbackUdpSocket&) = delete;

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  void send(const std::string& text) const {
    ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
  }

 private:
  static sockaddr_in loopback(int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    return a;
  }
  int fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to_;
  int port_ = 0;
};

}  // namespace mimi::testing
